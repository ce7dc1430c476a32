#ifndef BELLMAN_WORLDS_TEXT_FIELDS_H_
#define BELLMAN_WORLDS_TEXT_FIELDS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "bellman/mdp/mdp.h"

// What the text formats (Cassandra, CSV) share: fields read as numbers and
// indices, fields quoted in messages, and what their writers cannot say.
namespace bellman::internal {

// A number as the text formats write one: digits with a point, an exponent
// and a sign; no hexadecimal, NaN or infinity. nullopt otherwise, or when the
// value is beyond a double.
std::optional<double> ParseDecimal(std::string_view text);

// A non-negative integer written with digits only (at most 18 of them), or -1.
int64_t ParseIndex(std::string_view text);

// 'text' for a message, cut to 40 characters and "..." when longer.
std::string QuotedField(std::string_view text);

// Throws InvalidInput, naming the format and the first unavailable pair,
// when `mdp` has an action that is not available in some state: neither
// format can say so (each reads a state's missing action as an error, or the
// state as terminal), and dropping the fact would change the model.
void CheckEveryActionAvailable(const Mdp& mdp, const char* format);

}  // namespace bellman::internal

#endif  // BELLMAN_WORLDS_TEXT_FIELDS_H_
