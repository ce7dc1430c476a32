#ifndef BELLMAN_MDP_BASE_NAME_TABLE_H_
#define BELLMAN_MDP_BASE_NAME_TABLE_H_

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {

// The one wording of a name that is not among the valid ones, for every table
// of names (enums, registries): "unknown algorithm 'x'; available: a, b, c".
// `what` is the kind of name ("algorithm", "LP backend"); `valid` in the order
// a user should read them.
inline std::string UnknownNameMessage(std::string_view what,
                                      std::string_view name,
                                      const std::vector<std::string>& valid) {
  return "unknown " + std::string(what) + " '" + std::string(name) +
         "'; available: " + internal::JoinNames(valid);
}

// "a, b or c": for messages that say which choices something applies to.
inline std::string JoinNamesWithOr(const std::vector<std::string>& names) {
  std::string joined;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) joined += i + 1 == names.size() ? " or " : ", ";
    joined += names[i];
  }
  return joined;
}

template <typename Enum>
struct NamedValue {
  Enum value;
  const char* name;
};

// An enum's command-line names, the only list of them: Name, Parse and Names
// all read it, and Parse's error lists it.
template <typename Enum, std::size_t N>
struct NameTable {
  const char* what;
  std::array<NamedValue<Enum>, N> entries;

  // "unknown" for a value not in the table (a cast from an out-of-range int).
  constexpr const char* Name(Enum value) const {
    for (const NamedValue<Enum>& entry : entries) {
      if (entry.value == value) return entry.name;
    }
    return "unknown";
  }

  // Throws InvalidInput in UnknownNameMessage's words.
  Enum Parse(std::string_view name) const {
    for (const NamedValue<Enum>& entry : entries) {
      if (name == entry.name) return entry.value;
    }
    throw InvalidInput(UnknownNameMessage(what, name, Names()));
  }

  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const NamedValue<Enum>& entry : entries) names.push_back(entry.name);
    return names;
  }

  std::vector<Enum> Values() const {
    std::vector<Enum> values;
    for (const NamedValue<Enum>& entry : entries) values.push_back(entry.value);
    return values;
  }
};

// MakeNameTable<Color>("colour", {{Color::kRed, "red"}, {Color::kBlue,
// "blue"}}): the size is counted from the list.
template <typename Enum, std::size_t N>
constexpr NameTable<Enum, N> MakeNameTable(
    const char* what, const NamedValue<Enum> (&entries)[N]) {
  NameTable<Enum, N> table{what, {}};
  for (std::size_t i = 0; i < N; ++i) table.entries[i] = entries[i];
  return table;
}

}  // namespace bellman

#endif  // BELLMAN_MDP_BASE_NAME_TABLE_H_
