#ifndef BELLMAN_MDP_BASE_STRINGS_H_
#define BELLMAN_MDP_BASE_STRINGS_H_

#include <cstdio>
#include <string>
#include <vector>

namespace bellman {
// Message formatting for the library's own code; not part of the interface.
namespace internal {

// printf-style formatting into a std::string (g++ 12 has no <format>).
template <typename... Args>
std::string StrFormat(const char* format, Args... args) {
  const int size = std::snprintf(nullptr, 0, format, args...);
  std::string out(static_cast<size_t>(size), '\0');
  std::snprintf(out.data(), out.size() + 1, format, args...);
  return out;
}

// A number as a person would write it in a message: up to 12 significant
// digits.
inline std::string FormatNumber(double value) {
  return StrFormat("%.12g", value);
}

// "1 state", "3 states": a count and its noun, which takes an s unless the
// count is one.
inline std::string Counted(long long count, const std::string& noun) {
  return StrFormat("%lld %s%s", count, noun.c_str(), count == 1 ? "" : "s");
}

// "a, b, c": for messages that list the valid choices.
inline std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const std::string& name : names) {
    if (!joined.empty()) joined += ", ";
    joined += name;
  }
  return joined;
}

// `text` with &, <, > and " as entities: for text inside an XML or HTML
// element or a quoted attribute, where a name such as "a<b" would otherwise
// end the element.
inline std::string XmlEscaped(const std::string& text) {
  std::string escaped;
  for (const char c : text) {
    switch (c) {
      case '&':
        escaped += "&amp;";
        break;
      case '<':
        escaped += "&lt;";
        break;
      case '>':
        escaped += "&gt;";
        break;
      case '"':
        escaped += "&quot;";
        break;
      default:
        escaped += c;
    }
  }
  return escaped;
}

}  // namespace internal
}  // namespace bellman

#endif  // BELLMAN_MDP_BASE_STRINGS_H_
