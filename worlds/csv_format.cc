#include "bellman/worlds/csv_format.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/read_file.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/worlds/model_file.h"
#include "bellman/worlds/text_fields.h"

namespace bellman {
namespace {

using internal::StrFormat;

constexpr int64_t kMaxIndex = std::numeric_limits<int32_t>::max() - 2;

class Parser {
 public:
  Parser(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& message) const {
    throw InvalidInput(
        StrFormat("%s:%d: %s", source_.c_str(), line_, message.c_str()));
  }

  // The fields of one line, unquoted and trimmed.
  std::vector<std::string> Fields(std::string_view line) const {
    std::vector<std::string> fields;
    size_t pos = 0;
    while (true) {
      while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t')) {
        ++pos;
      }
      std::string field;
      if (pos < line.size() && line[pos] == '"') {
        ++pos;
        while (true) {
          if (pos == line.size()) Fail("a quoted field has no closing quote");
          if (line[pos] == '"') {
            if (pos + 1 < line.size() && line[pos + 1] == '"') {
              field += '"';
              pos += 2;
              continue;
            }
            ++pos;
            break;
          }
          field += line[pos++];
        }
        while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t')) {
          ++pos;
        }
        if (pos < line.size() && line[pos] != ',') {
          Fail("text after the closing quote of " +
               internal::QuotedField(field));
        }
      } else {
        const size_t comma = line.find(',', pos);
        const size_t end =
            comma == std::string_view::npos ? line.size() : comma;
        size_t last = end;
        while (last > pos &&
               (line[last - 1] == ' ' || line[last - 1] == '\t')) {
          --last;
        }
        field = std::string(line.substr(pos, last - pos));
        pos = end;
      }
      fields.push_back(std::move(field));
      if (pos >= line.size()) break;
      ++pos;  // the comma
    }
    return fields;
  }

  // States or actions: names or indices, one or the other.
  struct Kind {
    explicit Kind(const char* singular) : noun(singular) {}
    const char* noun;
    bool names = false;
    int first_line = 0;
    int64_t max_index = -1;
    std::unordered_map<std::string, int> index;
    std::vector<std::string> list;
    // The indices given, so that a file cannot declare more states than it
    // names (one row "2000000000,0,0,1,0" would ask for 2e9 states).
    std::unordered_set<int64_t> indices;
    int Count() const {
      return names ? static_cast<int>(list.size())
                   : static_cast<int>(max_index + 1);
    }
  };

  int Intern(Kind& kind, const std::string& field) {
    if (field.empty()) Fail(std::string("empty ") + kind.noun + " field");
    const int64_t index = internal::ParseIndex(field);
    const bool is_name = index < 0;
    if (is_name && internal::ParseDecimal(field)) {
      Fail(StrFormat(field[0] == '-' ? "%s index %s is negative"
                                     : "%s %s is a number but not an index "
                                       "(digits only: 0, 1, 2, ...)",
                     kind.noun, internal::QuotedField(field).c_str()));
    }
    if (kind.first_line == 0) {
      kind.first_line = line_;
      kind.names = is_name;
    } else if (kind.names != is_name) {
      Fail(
          StrFormat("%s %s is %s, but line %d gave %s; use names or indices "
                    "for every %s, not both",
                    kind.noun, internal::QuotedField(field).c_str(),
                    is_name ? "a name" : "an index", kind.first_line,
                    is_name ? "an index" : "a name", kind.noun));
    }
    if (!is_name) {
      if (index > kMaxIndex) {
        Fail(StrFormat("%s index %s is too large", kind.noun,
                       internal::QuotedField(field).c_str()));
      }
      kind.max_index = std::max(kind.max_index, index);
      kind.indices.insert(index);
      return static_cast<int>(index);
    }
    const auto [found, added] =
        kind.index.emplace(field, static_cast<int>(kind.list.size()));
    if (added) kind.list.push_back(field);
    return found->second;
  }

  void CheckIndicesCovered(const Kind& kind) const {
    if (kind.names ||
        static_cast<int64_t>(kind.indices.size()) == kind.max_index + 1) {
      return;
    }
    int64_t missing = 0;
    while (kind.indices.count(missing) > 0) ++missing;
    throw InvalidInput(StrFormat(
        "%s: %s %lld appears in no row, but the largest %s index is %lld; "
        "with indices, every one from 0 to the largest appears",
        source_.c_str(), kind.noun, static_cast<long long>(missing), kind.noun,
        static_cast<long long>(kind.max_index)));
  }

  double Number(const std::string& field, const char* what, bool probability) {
    const std::optional<double> value = internal::ParseDecimal(field);
    if (!value || (probability && (*value < 0.0 || *value > 1.0))) {
      Fail(StrFormat("expected %s, got %s", what,
                     internal::QuotedField(field).c_str()));
    }
    return *value;
  }

  Mdp Parse(std::string_view text, double tolerance) {
    struct Transition {
      int s, a, next;
      double p, r;
    };
    std::vector<Transition> transitions;
    std::vector<std::pair<int, double>> starts;
    std::unordered_map<int, int> start_line;
    bool header = false;
    size_t pos = 0;
    while (pos < text.size()) {
      ++line_;
      const size_t newline = text.find('\n', pos);
      const size_t end =
          newline == std::string_view::npos ? text.size() : newline;
      std::string_view line = text.substr(pos, end - pos);
      pos = end + 1;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      const size_t control = internal::FindControlByte(line);
      if (control != std::string_view::npos) {
        Fail(StrFormat("byte 0x%02x is a control code; a CSV file is text",
                       static_cast<unsigned char>(line[control])));
      }
      if (line.find_first_not_of(" \t") == std::string_view::npos ||
          line[line.find_first_not_of(" \t")] == '#') {
        continue;
      }
      const std::vector<std::string> fields = Fields(line);
      if (!header) {
        if (fields != std::vector<std::string>{"s", "a", "s'", "p", "r"}) {
          Fail("expected the header s,a,s',p,r, got " +
               internal::QuotedField(line));
        }
        header = true;
        continue;
      }
      if (fields.size() == 3 && fields[0] == "start") {
        const int s = Intern(states_, fields[1]);
        if (!start_line.emplace(s, line_).second) {
          Fail(StrFormat(
              "a second start row for state %s (the first is on "
              "line %d)",
              internal::QuotedField(fields[1]).c_str(), start_line[s]));
        }
        starts.emplace_back(
            s, Number(fields[2], "a start probability in [0, 1]", true));
        continue;
      }
      if (fields.size() != 5) {
        Fail(
            StrFormat("expected 5 fields s,a,s',p,r (or 3: start,STATE,P), "
                      "got %zu",
                      fields.size()));
      }
      Transition t;
      t.s = Intern(states_, fields[0]);
      t.a = Intern(actions_, fields[1]);
      t.next = Intern(states_, fields[2]);
      t.p = Number(fields[3], "a probability in [0, 1]", true);
      t.r = Number(fields[4], "a reward (a finite number)", false);
      transitions.push_back(t);
    }
    if (!header) {
      throw InvalidInput(source_ +
                         ": no header line; a CSV MDP starts with s,a,s',p,r");
    }
    if (transitions.empty()) {
      throw InvalidInput(source_ + ": no transition rows");
    }
    CheckIndicesCovered(states_);
    CheckIndicesCovered(actions_);
    const int S = states_.Count();
    const int A = actions_.Count();
    MdpBuilder builder(S, A);
    builder.SetContext(source_);
    builder.SetRowSumTolerance(tolerance);
    builder.Reserve(static_cast<int64_t>(transitions.size()));
    std::vector<uint8_t> has_rows(S, 0);
    for (const Transition& t : transitions) has_rows[t.s] = 1;
    for (int s = 0; s < S; ++s) {
      if (!has_rows[s]) builder.SetTerminal(s);
    }
    for (const Transition& t : transitions) {
      builder.AddTransition(t.s, t.a, t.next, t.p, t.r);
    }
    if (!starts.empty()) {
      std::vector<double> start(S, 0.0);
      for (const auto& [s, p] : starts) start[s] = p;
      builder.SetStartDistribution(std::move(start));
    }
    if (states_.names) builder.SetStateNames(states_.list);
    if (actions_.names) builder.SetActionNames(actions_.list);
    return std::move(builder).Build();
  }

 private:
  const std::string& source_;
  int line_ = 0;
  Kind states_{"state"};
  Kind actions_{"action"};
};

// A field as the reader reads it back: quoted where it holds a comma, a
// quote or surrounding spaces.
std::string Field(const std::string& text) {
  const bool quote = text.find_first_of(",\"\r\n") != std::string::npos ||
                     text.front() == ' ' || text.back() == ' ' ||
                     text.front() == '\t' || text.back() == '\t' ||
                     text.front() == '#';
  if (!quote) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::vector<std::string> Names(int count, std::string (Mdp::*name)(int) const,
                               const Mdp& mdp, const char* plural,
                               std::vector<std::string>* warnings) {
  std::vector<std::string> names;
  std::unordered_set<std::string> seen;
  for (int k = 0; k < count; ++k) {
    std::string text = (mdp.*name)(k);
    if (text.empty() || internal::ParseIndex(text) >= 0 ||
        text.find('\n') != std::string::npos || !seen.insert(text).second) {
      if (warnings != nullptr) {
        warnings->push_back(StrFormat(
            "the %s are written as indices: '%s' cannot be a name in the CSV "
            "format (names are distinct, not empty and not integers)",
            plural, text.c_str()));
      }
      names.clear();
      for (int j = 0; j < count; ++j) names.push_back(std::to_string(j));
      return names;
    }
    names.push_back(Field(text));
  }
  return names;
}

}  // namespace

Mdp ParseMdpCsv(std::string_view text, const std::string& source,
                double row_sum_tolerance) {
  return Parser(source).Parse(WithoutByteOrderMark(text), row_sum_tolerance);
}

Mdp ReadMdpCsv(const std::string& path, double row_sum_tolerance) {
  return ParseMdpCsv(ReadTextFile(path, "MDP"), path, row_sum_tolerance);
}

std::string WriteMdpCsv(const Mdp& mdp, std::vector<std::string>* warnings) {
  internal::CheckEveryActionAvailable(mdp, "CSV");
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  const std::vector<std::string> states =
      Names(S, &Mdp::state_name, mdp, "states", warnings);
  const std::vector<std::string> actions =
      Names(A, &Mdp::action_name, mdp, "actions", warnings);
  std::string out = "s,a,s',p,r\n";
  for (int s = 0; s < S; ++s) {
    out += "start," + states[s] + "," +
           ExactNumber(mdp.start_distribution()[s]) + "\n";
  }
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      const int64_t row = mdp.row(s, a);
      for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
           ++k) {
        out += states[s] + "," + actions[a] + "," +
               states[mdp.next_states()[k]] + "," +
               ExactNumber(mdp.probabilities()[k]) + "," +
               ExactNumber(mdp.rewards()[k]) + "\n";
      }
    }
  }
  return out;
}

}  // namespace bellman
