#include "bellman/tools/cli/policy_source.h"

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/read_file.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

// A word of the file as a message shows it: bytes outside printable ASCII as
// \xNN, cut short when long (a binary file may be one long "word").
std::string Printable(const std::string& word) {
  constexpr size_t kMaxShown = 24;
  std::string shown;
  for (size_t k = 0; k < word.size() && k < kMaxShown; ++k) {
    const unsigned char c = static_cast<unsigned char>(word[k]);
    shown += c >= 0x20 && c < 0x7f ? std::string(1, static_cast<char>(c))
                                   : internal::StrFormat("\\x%02x", c);
  }
  if (word.size() > kMaxShown) shown += "...";
  return shown;
}

}  // namespace

DeterministicPolicy ParsePolicy(const std::string& file_text,
                                const std::string& path, int num_states,
                                int num_actions) {
  const std::string_view text = WithoutByteOrderMark(file_text);
  DeterministicPolicy policy;
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos &&
      (text[first] == '[' || text[first] == '{')) {
    nlohmann::json json;
    try {
      json = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      // Not only parse_error: a number too large for a double (1e400) is an
      // out_of_range.
      throw InvalidInput(path + ": not valid JSON: " + e.what());
    }
    if (json.is_object()) {
      if (!json.contains("policy")) {
        throw InvalidInput(path + ": a JSON object needs a \"policy\" array");
      }
      json = json["policy"];
    }
    if (!json.is_array()) {
      throw InvalidInput(path + ": the policy must be an array of actions");
    }
    for (size_t k = 0; k < json.size(); ++k) {
      // An integer beyond int's range is not an action either, and must not
      // wrap into one.
      const nlohmann::json& entry = json[k];
      const bool fits_int =
          entry.is_number_unsigned()
              ? entry.get<uint64_t>() <= std::numeric_limits<int>::max()
              : entry.is_number_integer() &&
                    entry.get<int64_t>() >= std::numeric_limits<int>::min() &&
                    entry.get<int64_t>() <= std::numeric_limits<int>::max();
      if (!fits_int) {
        throw InvalidInput(
            internal::StrFormat("%s: entry %zu (%s) is not an action index",
                                path.c_str(), k, entry.dump().c_str()));
      }
      policy.push_back(entry.get<int>());
    }
  } else {
    std::istringstream in{std::string(text)};
    std::string word;
    while (in >> word) {
      size_t used = 0;
      int action = -1;
      try {
        action = std::stoi(word, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != word.size()) {
        throw InvalidInput(internal::StrFormat(
            "%s: entry %zu ('%s') is not an action index", path.c_str(),
            policy.size(), Printable(word).c_str()));
      }
      policy.push_back(action);
    }
  }
  if (static_cast<int>(policy.size()) != num_states) {
    throw InvalidInput(internal::StrFormat(
        "%s: %zu actions for a world of %d states (one per state, terminal "
        "states included)",
        path.c_str(), policy.size(), num_states));
  }
  for (int s = 0; s < num_states; ++s) {
    if (policy[s] < 0 || policy[s] >= num_actions) {
      throw InvalidInput(
          internal::StrFormat("%s: state %d has action %d; actions are 0 to %d",
                              path.c_str(), s, policy[s], num_actions - 1));
    }
  }
  return policy;
}

DeterministicPolicy ReadPolicyFile(const std::string& path, const Mdp& mdp) {
  DeterministicPolicy policy =
      ParsePolicy(ReadWholeFile(path, "policy"), path, mdp.num_shown_states(),
                  mdp.num_actions());
  // The model's own states are terminal: their action is never used.
  policy.resize(mdp.num_states(), 0);
  return policy;
}

ChosenPolicy ChoosePolicy(const std::string& policy_file, const Mdp& mdp,
                          double gamma) {
  if (!policy_file.empty()) {
    return {ReadPolicyFile(policy_file, mdp), "policy file " + policy_file};
  }
  PlanningOptions course;
  course.gamma = gamma;
  PlanningResult planned = Plan(mdp, course);
  return {
      std::move(planned.policy),
      "value iteration at the course's defaults, " + planned.summary.message};
}

}  // namespace bellman
