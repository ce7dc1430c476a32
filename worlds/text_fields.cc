#include "bellman/worlds/text_fields.h"

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman::internal {

std::optional<double> ParseDecimal(std::string_view text) {
  if (text.empty() || text.size() > 64) return std::nullopt;
  bool digit = false;
  for (const char c : text) {
    if (c >= '0' && c <= '9') {
      digit = true;
    } else if (c != '.' && c != '+' && c != '-' && c != 'e' && c != 'E') {
      return std::nullopt;
    }
  }
  if (!digit) return std::nullopt;
  const std::string copy(text);
  char* end = nullptr;
  const double value = std::strtod(copy.c_str(), &end);
  if (end != copy.c_str() + copy.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

int64_t ParseIndex(std::string_view text) {
  if (text.empty() || text.size() > 18) return -1;
  int64_t value = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return -1;
    value = value * 10 + (c - '0');
  }
  return value;
}

namespace {

// Appends a compact JSON text of `value` to `out` until `out` holds more than
// kMaxQuoted bytes; the recursion is as deep as the part shown.
void AppendJson(const nlohmann::json& value, std::string& out) {
  if (value.is_array() || value.is_object()) {
    out += value.is_array() ? '[' : '{';
    bool first = true;
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (out.size() > kMaxQuoted) return;
      if (!first) out += ',';
      first = false;
      if (value.is_object()) {
        AppendJson(nlohmann::json(it.key()), out);
        out += ':';
      }
      AppendJson(*it, out);
    }
    out += value.is_array() ? ']' : '}';
  } else if (value.is_string()) {
    // Only the start of a long string is shown; dump() replaces a UTF-8
    // sequence the cut breaks.
    const std::string& text = value.get_ref<const std::string&>();
    out += nlohmann::json(text.substr(0, kMaxQuoted + 1))
               .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  } else {
    out += value.dump();
  }
}

// `text` cut to kMaxQuoted bytes with "...", never inside a UTF-8 sequence.
std::string Shortened(std::string text) {
  if (text.size() <= kMaxQuoted) return text;
  size_t cut = kMaxQuoted - 3;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) {
    --cut;
  }
  return text.substr(0, cut) + "...";
}

}  // namespace

size_t FindControlByte(std::string_view text) {
  for (size_t k = 0; k < text.size(); ++k) {
    const unsigned char c = static_cast<unsigned char>(text[k]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' &&
         c != '\v') ||
        c == 0x7f) {
      return k;
    }
  }
  return std::string_view::npos;
}

std::string QuotedJson(const nlohmann::json& value) {
  // dump() would print a float as written back ("0.25"); FormatNumber
  // matches the builder's messages.
  if (value.is_number_float()) return FormatNumber(value.get<double>());
  std::string text;
  AppendJson(value, text);
  return Shortened(std::move(text));
}

void CheckEveryActionAvailable(const Mdp& mdp, const char* format) {
  if (!mdp.has_unavailable_actions()) return;
  for (int s = 0; s < mdp.num_states(); ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      if (mdp.is_available(s, a)) continue;
      throw InvalidInput(StrFormat(
          "the %s format cannot say that an action is not available in a "
          "state (action %d, %s, in state %d, %s); write JSON instead",
          format, a, mdp.action_name(a).c_str(), s, mdp.state_name(s).c_str()));
    }
  }
}

}  // namespace bellman::internal
