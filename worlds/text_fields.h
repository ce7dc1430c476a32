#ifndef BELLMAN_WORLDS_TEXT_FIELDS_H_
#define BELLMAN_WORLDS_TEXT_FIELDS_H_

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "bellman/mdp/base/quoted_field.h"
#include "bellman/mdp/mdp.h"

// What the text formats (Cassandra, CSV) share: fields read as numbers and
// indices, fields quoted in messages (QuotedField, in mdp/base/quoted_field.h,
// for every file reader), and what their writers cannot say.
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

// Throws InvalidInput, naming the format and the first unavailable pair,
// when `mdp` has an action that is not available in some state: neither
// format can say so (each reads a state's missing action as an error, or the
// state as terminal), and dropping the fact would change the model.
void CheckEveryActionAvailable(const Mdp& mdp, const char* format);

}  // namespace bellman::internal

#endif  // BELLMAN_WORLDS_TEXT_FIELDS_H_
