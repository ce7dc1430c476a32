#include "bellman/worlds/text_fields.h"

#include <cmath>
#include <cstdlib>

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

std::string QuotedField(std::string_view text) {
  constexpr size_t kMaxLength = 40;
  std::string shown(text.substr(0, kMaxLength));
  if (text.size() > kMaxLength) shown += "...";
  return "'" + shown + "'";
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
