#ifndef BELLMAN_WORLDS_TEXT_FIELDS_H_
#define BELLMAN_WORLDS_TEXT_FIELDS_H_

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "bellman/mdp/base/quoted_field.h"

// What the text formats' readers (Cassandra, CSV) share: fields read as
// numbers and indices, and fields quoted in messages (QuotedField, in
// mdp/base/quoted_field.h, for every file reader).
namespace bellman::internal {

// A number as the text formats write one: digits with a point, an exponent
// and a sign; no hexadecimal, NaN or infinity. nullopt otherwise, or when the
// value is beyond a double.
std::optional<double> ParseDecimal(std::string_view text);

// A non-negative integer written with digits only (at most 18 of them), or -1.
int64_t ParseIndex(std::string_view text);

// The offset of the first byte of `text` that is a control code other than
// whitespace (0x00-0x1f but tab, newline, CR, form feed, vertical tab; 0x7f),
// or npos: no text format has one, and a binary file has one early.
size_t FindControlByte(std::string_view text);

// The JSON document `text` as the JSON readers build it (worlds/mdp_json.cc):
// a syntax error is "source:line:column: not valid JSON: ...", and a key
// given twice in one object is an error, not a silent choice of the last.
nlohmann::json ParseJsonTree(std::string_view text, const std::string& source);

// A JSON value as a message quotes it: compact JSON cut to 40 bytes and "..."
// when longer; a float alone as FormatNumber writes it. Only the part shown is
// walked, so a value nested a million levels deep costs no deep recursion.
std::string QuotedJson(const nlohmann::json& value);

}  // namespace bellman::internal

#endif  // BELLMAN_WORLDS_TEXT_FIELDS_H_
