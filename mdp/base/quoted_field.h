#ifndef BELLMAN_MDP_BASE_QUOTED_FIELD_H_
#define BELLMAN_MDP_BASE_QUOTED_FIELD_H_

#include <cstddef>
#include <string>
#include <string_view>

// How every file reader quotes what it read in a message.
namespace bellman::internal {

// The most bytes of a field or value that a message quotes.
constexpr size_t kMaxQuoted = 40;

// 'text' for a message, cut to 40 bytes and "..." when longer. Bytes that
// would reach a terminal as control codes or broken UTF-8 (a binary file read
// as text) are shown as \xNN; valid UTF-8 is shown as it is.
std::string QuotedField(std::string_view text);

}  // namespace bellman::internal

#endif  // BELLMAN_MDP_BASE_QUOTED_FIELD_H_
