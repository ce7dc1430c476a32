#include "bellman/mdp/base/quoted_field.h"

#include "bellman/mdp/base/strings.h"

namespace bellman::internal {
namespace {

// The length of the valid UTF-8 sequence of two to four bytes at `text`'s
// start, or 0.
size_t Utf8SequenceLength(std::string_view text) {
  const unsigned char lead = static_cast<unsigned char>(text[0]);
  const size_t length = lead >= 0xC2 && lead <= 0xDF   ? 2
                        : lead >= 0xE0 && lead <= 0xEF ? 3
                        : lead >= 0xF0 && lead <= 0xF4 ? 4
                                                       : 0;
  if (length == 0 || text.size() < length) return 0;
  for (size_t k = 1; k < length; ++k) {
    if ((static_cast<unsigned char>(text[k]) & 0xC0) != 0x80) return 0;
  }
  return length;
}

}  // namespace

std::string QuotedField(std::string_view text) {
  std::string shown;
  size_t k = 0;
  while (k < text.size() && k < kMaxQuoted) {
    const unsigned char c = static_cast<unsigned char>(text[k]);
    const size_t sequence = c >= 0x80 ? Utf8SequenceLength(text.substr(k)) : 0;
    if (sequence > 0) {
      shown.append(text.substr(k, sequence));
      k += sequence;
    } else {
      shown += c >= 0x20 && c < 0x7f ? std::string(1, static_cast<char>(c))
                                     : StrFormat("\\x%02x", c);
      ++k;
    }
  }
  if (k < text.size()) shown += "...";
  return "'" + shown + "'";
}

}  // namespace bellman::internal
