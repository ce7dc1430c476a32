#include "bellman/tools/cli/policy_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/read_file.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/worlds/text_fields.h"

namespace bellman {
namespace {

// A word that starts as a number does ("3", "-1", ".5", "1e400").
bool LooksLikeNumber(const std::string& word) {
  const char c = word.empty() ? '\0' : word.front();
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
}

// A word a user meant as a name: it starts with a letter or '_' and is
// printable ASCII. Anything else that is neither an index nor a name (binary
// bytes) is reported as not an action index.
bool LooksLikeName(const std::string& word) {
  if (word.empty()) return false;
  const unsigned char c = static_cast<unsigned char>(word.front());
  if (!std::isalpha(c) && c != '_') return false;
  for (const char byte : word) {
    if (byte < 0x21 || byte > 0x7e) return false;
  }
  return true;
}

// An integer beyond int's range is not an action either, and must not wrap
// into one.
bool FitsInt(const nlohmann::json& item) {
  return item.is_number_unsigned()
             ? item.get<uint64_t>() <= std::numeric_limits<int>::max()
             : item.is_number_integer() &&
                   item.get<int64_t>() >= std::numeric_limits<int>::min() &&
                   item.get<int64_t>() <= std::numeric_limits<int>::max();
}

// One state's entry before it is checked against the model.
struct Entry {
  enum Kind { kIndex, kName, kRow } kind = kIndex;
  int index = 0;            // kIndex
  std::string name;         // kName
  std::vector<double> row;  // kRow
};

class PolicyReader {
 public:
  PolicyReader(const std::string& source, int num_states,
               const std::vector<std::string>& action_names)
      : source_(source),
        num_states_(num_states),
        names_(action_names),
        num_actions_(static_cast<int>(action_names.size())) {}

  std::vector<Entry> FromJson(std::string_view text) const {
    nlohmann::json json = internal::ParseJsonTree(text, source_);
    if (json.is_object()) {
      if (!json.contains("policy")) {
        throw InvalidInput(source_ +
                           ": a JSON object needs a \"policy\" array");
      }
      // Moved, not copied: a copy recurses as deep as the value nests.
      nlohmann::json policy = std::move(json["policy"]);
      json = std::move(policy);
    }
    if (!json.is_array()) {
      throw InvalidInput(source_ +
                         ": the policy must be an array with one entry per "
                         "state (an action index, an action name or a row of "
                         "probabilities)");
    }
    std::vector<Entry> entries;
    for (size_t k = 0; k < json.size(); ++k) {
      const nlohmann::json& item = json[k];
      Entry entry;
      if (item.is_string()) {
        entry.index = NameIndex(k, item.get<std::string>());
      } else if (item.is_array()) {
        entry.kind = Entry::kRow;
        for (size_t a = 0; a < item.size(); ++a) {
          if (!item[a].is_number()) {
            throw InvalidInput(internal::StrFormat(
                "%s: state %zu: entry %zu of its row (%s) is not a "
                "probability",
                source_.c_str(), k, a, internal::QuotedJson(item[a]).c_str()));
          }
          entry.row.push_back(item[a].get<double>());
        }
      } else if (FitsInt(item)) {
        entry.index = item.get<int>();
      } else {
        throw InvalidInput(internal::StrFormat(
            "%s: entry %zu (%s) is not an action index", source_.c_str(), k,
            internal::QuotedJson(item).c_str()));
      }
      entries.push_back(std::move(entry));
    }
    return entries;
  }

  std::vector<Entry> FromText(std::string_view text) const {
    std::vector<std::vector<std::string>> lines;
    std::istringstream in{std::string(text)};
    for (std::string line; std::getline(in, line);) {
      std::istringstream words(line);
      std::vector<std::string> tokens;
      for (std::string word; words >> word;) tokens.push_back(word);
      if (!tokens.empty()) lines.push_back(std::move(tokens));
    }
    if (AreRows(lines)) return Rows(lines);
    std::vector<Entry> entries;
    for (const std::vector<std::string>& line : lines) {
      for (const std::string& word : line) {
        entries.push_back(Action(word, static_cast<int>(entries.size())));
      }
    }
    return entries;
  }

  ParsedPolicy Check(const std::vector<Entry>& entries) const {
    const bool any_row = std::any_of(
        entries.begin(), entries.end(),
        [](const Entry& entry) { return entry.kind == Entry::kRow; });
    if (static_cast<int>(entries.size()) != num_states_) {
      throw InvalidInput(internal::StrFormat(
          "%s: %zu %s for a world of %d states (one per state, terminal "
          "states included)",
          source_.c_str(), entries.size(),
          any_row ? "rows of probabilities" : "actions", num_states_));
    }
    ParsedPolicy parsed{StochasticPolicy(num_states_, num_actions_), {}, -1};
    DeterministicPolicy actions(num_states_, 0);
    for (int s = 0; s < num_states_; ++s) {
      std::span<double> pi = parsed.probabilities.mutable_row(s);
      std::fill(pi.begin(), pi.end(), 0.0);
      const Entry& entry = entries[s];
      if (entry.kind == Entry::kRow) {
        CheckRow(s, entry.row);
        double sum = 0.0;
        for (const double p : entry.row) sum += p;
        int support = 0;
        for (int a = 0; a < num_actions_; ++a) {
          pi[a] = entry.row[a] / sum;
          if (pi[a] > 0.0) {
            ++support;
            actions[s] = a;
          }
        }
        if (support > 1 && parsed.first_spread_state < 0) {
          parsed.first_spread_state = s;
        }
        continue;
      }
      actions[s] = IndexInRange(s, entry.index);
      pi[actions[s]] = 1.0;
    }
    if (parsed.deterministic()) parsed.actions = std::move(actions);
    return parsed;
  }

 private:
  // Rows when there are several actions, every line holds num_actions
  // words, and either some word is a number but not an integer ("0.5",
  // "nan") or there is one line of numbers per state: read as actions such a
  // text has num_actions entries per state and could not be a policy.
  bool AreRows(const std::vector<std::vector<std::string>>& lines) const {
    if (num_actions_ < 2 || lines.empty()) return false;
    bool fraction = false;
    bool numbers = true;
    for (const std::vector<std::string>& line : lines) {
      if (static_cast<int>(line.size()) != num_actions_) return false;
      for (const std::string& word : line) {
        if (!LooksLikeNumber(word)) numbers = false;
        char* end = nullptr;
        std::strtod(word.c_str(), &end);
        if (end == word.c_str() + word.size() &&
            word.find_first_of(".eEnNiI") != std::string::npos) {
          fraction = true;
        }
      }
    }
    return fraction ||
           (numbers && static_cast<int>(lines.size()) == num_states_);
  }

  std::vector<Entry> Rows(
      const std::vector<std::vector<std::string>>& lines) const {
    std::vector<Entry> entries;
    for (size_t s = 0; s < lines.size(); ++s) {
      Entry entry;
      entry.kind = Entry::kRow;
      for (size_t a = 0; a < lines[s].size(); ++a) {
        const std::string& word = lines[s][a];
        char* end = nullptr;
        const double p = std::strtod(word.c_str(), &end);
        if (end != word.c_str() + word.size()) {
          throw InvalidInput(internal::StrFormat(
              "%s: state %zu: entry %zu of its row (%s) is not a "
              "probability",
              source_.c_str(), s, a, internal::QuotedField(word).c_str()));
        }
        entry.row.push_back(p);
      }
      entries.push_back(std::move(entry));
    }
    return entries;
  }

  Entry Action(const std::string& word, int position) const {
    Entry entry;
    size_t used = 0;
    try {
      entry.index = std::stoi(word, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != 0 && used == word.size()) return entry;
    if (!LooksLikeNumber(word) && (LooksLikeName(word) || IsName(word))) {
      entry.index = NameIndex(position, word);
      return entry;
    }
    throw InvalidInput(internal::StrFormat(
        "%s: entry %d (%s) is not an action index", source_.c_str(), position,
        internal::QuotedField(word).c_str()));
  }

  bool IsName(const std::string& word) const {
    return std::find(names_.begin(), names_.end(), word) != names_.end();
  }

  // Text and JSON entries are states in order, so a name's position is its
  // state.
  int NameIndex(size_t s, const std::string& name) const {
    for (int a = 0; a < num_actions_; ++a) {
      if (names_[a] == name) return a;
    }
    throw InvalidInput(internal::StrFormat(
        "%s: state %zu has action %s, which the model does not have; its "
        "actions are %s",
        source_.c_str(), s, internal::QuotedField(name).c_str(),
        internal::JoinNames(names_).c_str()));
  }

  int IndexInRange(int s, int index) const {
    if (index < 0 || index >= num_actions_) {
      throw InvalidInput(
          internal::StrFormat("%s: state %d has action %d; actions are 0 to %d",
                              source_.c_str(), s, index, num_actions_ - 1));
    }
    return index;
  }

  void CheckRow(int s, const std::vector<double>& row) const {
    if (static_cast<int>(row.size()) != num_actions_) {
      throw InvalidInput(internal::StrFormat(
          "%s: state %d has %zu probabilities; the model has %d actions (%s)",
          source_.c_str(), s, row.size(), num_actions_,
          internal::JoinNames(names_).c_str()));
    }
    double sum = 0.0;
    for (int a = 0; a < num_actions_; ++a) {
      if (!std::isfinite(row[a]) || row[a] < 0.0) {
        throw InvalidInput(internal::StrFormat(
            "%s: state %d: action %s has probability %s; probabilities must "
            "be finite and >= 0",
            source_.c_str(), s, names_[a].c_str(),
            internal::FormatNumber(row[a]).c_str()));
      }
      sum += row[a];
    }
    if (!(std::abs(sum - 1.0) <= kPolicyRowSumTolerance)) {
      throw InvalidInput(internal::StrFormat(
          "%s: state %d: probabilities sum to %s, not 1 (tolerance %s)",
          source_.c_str(), s, internal::FormatNumber(sum).c_str(),
          internal::FormatNumber(kPolicyRowSumTolerance).c_str()));
    }
  }

  const std::string& source_;
  int num_states_;
  const std::vector<std::string>& names_;
  int num_actions_;
};

}  // namespace

ParsedPolicy ParsePolicyText(const std::string& file_text,
                             const std::string& source, int num_states,
                             const std::vector<std::string>& action_names) {
  const std::string_view text = WithoutByteOrderMark(file_text);
  const PolicyReader reader(source, num_states, action_names);
  const size_t first = text.find_first_not_of(" \t\r\n");
  const bool json =
      first != std::string::npos && (text[first] == '[' || text[first] == '{');
  return reader.Check(json ? reader.FromJson(text) : reader.FromText(text));
}

std::vector<std::string> ActionNames(const Mdp& mdp) {
  std::vector<std::string> names;
  for (int a = 0; a < mdp.num_actions(); ++a) {
    names.push_back(mdp.action_name(a));
  }
  return names;
}

namespace {

// Refuses a policy that takes (or gives probability to) an action its state
// does not have, naming both and the state's actions.
void CheckAvailable(const ParsedPolicy& policy, const std::string& path,
                    const Mdp& mdp) {
  if (!mdp.has_unavailable_actions()) return;
  for (int s = 0; s < mdp.num_shown_states(); ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      if (mdp.is_available(s, a) ||
          policy.probabilities.probability(s, a) == 0.0)
        continue;
      std::string actions;
      for (const int b : mdp.available_actions(s)) {
        actions += (actions.empty() ? "" : ", ") + mdp.action_name(b);
      }
      throw InvalidInput(internal::StrFormat(
          "%s: state %d (%s) has action '%s', which is not available there; "
          "its actions are %s",
          path.c_str(), s, mdp.state_name(s).c_str(),
          mdp.action_name(a).c_str(), actions.c_str()));
    }
  }
}

}  // namespace

ParsedPolicy ReadPolicyFile(const std::string& path, const Mdp& mdp) {
  ParsedPolicy shown =
      ParsePolicyText(ReadTextFile(path, "policy"), path,
                      mdp.num_shown_states(), ActionNames(mdp));
  CheckAvailable(shown, path, mdp);
  if (mdp.num_shown_states() == mdp.num_states()) return shown;
  // The model's own states are terminal: their action is never used.
  ParsedPolicy full{StochasticPolicy(mdp.num_states(), mdp.num_actions()),
                    {},
                    shown.first_spread_state};
  for (int s = 0; s < mdp.num_states(); ++s) {
    std::span<double> pi = full.probabilities.mutable_row(s);
    std::fill(pi.begin(), pi.end(), 0.0);
    if (s < mdp.num_shown_states()) {
      const std::span<const double> given = shown.probabilities.row(s);
      std::copy(given.begin(), given.end(), pi.begin());
    } else {
      pi[0] = 1.0;
    }
  }
  if (shown.deterministic()) {
    full.actions = std::move(shown.actions);
    full.actions.resize(mdp.num_states(), 0);
  }
  return full;
}

ChosenPolicy ChoosePolicy(const std::string& policy_file, const Mdp& mdp,
                          double gamma) {
  if (!policy_file.empty()) {
    return {ReadPolicyFile(policy_file, mdp), "policy file " + policy_file,
            policy_file};
  }
  PlanningOptions course;
  course.gamma = gamma;
  PlanningResult planned = Plan(mdp, course);
  ParsedPolicy policy{
      StochasticPolicy::FromDeterministic(planned.policy, mdp.num_actions()),
      std::move(planned.policy), -1};
  return {
      std::move(policy),
      "value iteration at the course's defaults, " + planned.summary.message,
      ""};
}

const DeterministicPolicy& OneActionPerState(const ChosenPolicy& chosen,
                                             const Mdp& mdp,
                                             const std::string& needs) {
  const ParsedPolicy& policy = chosen.policy;
  if (policy.deterministic()) return policy.actions;
  const int s = policy.first_spread_state;
  std::vector<std::string> shares;
  for (int a = 0; a < mdp.num_actions(); ++a) {
    const double p = policy.probabilities.probability(s, a);
    if (p > 0.0) {
      shares.push_back(mdp.action_name(a) + " " + internal::FormatNumber(p));
    }
  }
  throw InvalidInput(internal::StrFormat(
      "%s: state %d spreads its probability over several actions (%s); %s",
      chosen.file.c_str(), s, internal::JoinNames(shares).c_str(),
      needs.c_str()));
}

}  // namespace bellman
