#include "bellman/worlds/cassandra_format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <limits>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/read_file.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/worlds/model_sources.h"
#include "bellman/worlds/text_fields.h"

namespace bellman {
namespace {

using internal::FormatNumber;
using internal::StrFormat;

// The builder indexes entries with int32.
constexpr int64_t kMaxEntries = std::numeric_limits<int32_t>::max();
// What one stored entry costs while reading: the entry, and its share of the
// model built from it.
constexpr double kBytesPerEntry = 40.0;

struct Token {
  std::string_view text;  // empty at the end of the file
  int line = 0;
};

// Words of the file: ':' is a word of its own, whitespace separates the
// others, and '#' starts a comment that runs to the end of the line.
class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}

  const Token& Peek(size_t ahead = 0) {
    while (ahead_.size() <= ahead) ahead_.push_back(Scan());
    return ahead_[ahead];
  }
  Token Next() {
    Peek();
    Token token = ahead_.front();
    ahead_.pop_front();
    return token;
  }

 private:
  Token Scan() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++pos_;
      } else if (c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
    // The end of the file is placed on the line of the last word, where a
    // reader looks for what is missing.
    if (pos_ == text_.size()) return Token{{}, last_line_};
    const size_t begin = pos_;
    if (text_[pos_] == ':') {
      ++pos_;
    } else {
      while (pos_ < text_.size() && !IsSeparator(text_[pos_])) ++pos_;
    }
    last_line_ = line_;
    return Token{text_.substr(begin, pos_ - begin), line_};
  }
  static bool IsSeparator(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' ||
           c == '\v' || c == ':' || c == '#';
  }

  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
  int last_line_ = 1;
  std::deque<Token> ahead_;
};

// A token as a message quotes it.
std::string Quoted(std::string_view text) {
  return text.empty() ? "the end of the file" : internal::QuotedField(text);
}

bool IsKeyword(std::string_view word) {
  return word == "discount" || word == "values" || word == "states" ||
         word == "actions" || word == "observations" || word == "start" ||
         word == "T" || word == "O" || word == "R";
}

// The states, the actions or the observations: a count, and names if the
// file gave them.
struct Axis {
  Axis(const char* singular, const char* many) : noun(singular), plural(many) {}
  const char* noun;    // "state"
  const char* plural;  // "states"
  int count = 0;       // 0 until declared
  int line = 0;        // where it was declared
  std::vector<std::string> names;
  std::unordered_map<std::string, int> index;
};

// Entries [begin, end) of an axis: one, or all of them for '*'.
struct Range {
  int begin;
  int end;
};

// A reward statement's entries, keyed by (a, s, s', o) with -1 where the
// statement had '*'; one table per pattern of wildcards, so that finding the
// statement that last set an entry takes one look-up per pattern in use.
struct RewardRule {
  double value;
  int64_t order;
};
struct KeyHash {
  size_t operator()(const std::array<int, 4>& key) const {
    uint64_t hash = 1469598103934665603ull;
    for (const int part : key) {
      hash = (hash ^ static_cast<uint32_t>(part)) * 1099511628211ull;
    }
    return static_cast<size_t>(hash);
  }
};
using RewardTable = std::unordered_map<std::array<int, 4>, RewardRule, KeyHash>;

// One row of T or O as the statements set it: (column, value) in the order
// set, so that the last one of a column wins.
using Row = std::vector<std::pair<int32_t, double>>;

class Parser {
 public:
  Parser(std::string_view text, const std::string& source, double tolerance)
      : lexer_(text), source_(source), tolerance_(tolerance) {}

  ModelFile Parse() {
    while (!lexer_.Peek().text.empty()) Statement();
    return Build();
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& message) const {
    throw InvalidInput(
        StrFormat("%s:%d: %s", source_.c_str(), line, message.c_str()));
  }
  [[noreturn]] void Fail(const std::string& message) const {
    throw InvalidInput(source_ + ": " + message);
  }

  // True when the next tokens start a statement ("T :", "start include :").
  bool AtStatement() {
    const std::string_view word = lexer_.Peek().text;
    if (word.empty()) return true;
    if (word == "start" && (lexer_.Peek(1).text == "include" ||
                            lexer_.Peek(1).text == "exclude")) {
      return lexer_.Peek(2).text == ":";
    }
    return IsKeyword(word) && lexer_.Peek(1).text == ":";
  }

  void ExpectColon(const Token& after) {
    const Token colon = lexer_.Next();
    if (colon.text != ":") {
      Fail(colon.line, "expected ':' after '" + std::string(after.text) +
                           "', got " + Quoted(colon.text));
    }
  }

  void Statement() {
    const Token word = lexer_.Next();
    if (word.text == "start" &&
        (lexer_.Peek().text == "include" || lexer_.Peek().text == "exclude")) {
      const Token kind = lexer_.Next();
      ExpectColon(kind);
      StartList(word, kind.text == "include");
      return;
    }
    if (!IsKeyword(word.text)) {
      Fail(word.line,
           "expected a statement (discount:, values:, states:, actions:, "
           "observations:, start:, T:, O: or R:), got " +
               Quoted(word.text) +
               (internal::ParseDecimal(word.text)
                    ? " (a row or matrix above has more "
                      "numbers than it needs?)"
                    : ""));
    }
    ExpectColon(word);
    if (word.text == "discount") {
      Discount(word);
    } else if (word.text == "values") {
      Values(word);
    } else if (word.text == "states") {
      Declare(word, states_);
    } else if (word.text == "actions") {
      Declare(word, actions_);
    } else if (word.text == "observations") {
      if (first_reward_or_observation_line_ > 0) {
        Fail(word.line, StrFormat("observations: after the first O: or R: "
                                  "(line %d), whose rows it sizes",
                                  first_reward_or_observation_line_));
      }
      Declare(word, observations_);
    } else if (word.text == "start") {
      Start(word);
    } else if (word.text == "T") {
      Transition(word);
    } else if (word.text == "O") {
      Observation(word);
    } else {
      Reward(word);
    }
  }

  void Once(const Token& word, int& line) {
    if (line > 0) {
      Fail(word.line, StrFormat("%s: given twice (first on line %d)",
                                std::string(word.text).c_str(), line));
    }
    line = word.line;
  }

  void Discount(const Token& word) {
    Once(word, discount_line_);
    const Token value = lexer_.Next();
    const std::optional<double> discount = internal::ParseDecimal(value.text);
    if (!discount || *discount < 0.0 || *discount > 1.0) {
      Fail(value.line,
           "discount must be a number in [0, 1], got " + Quoted(value.text));
    }
    discount_ = *discount;
  }

  void Values(const Token& word) {
    Once(word, values_line_);
    const Token value = lexer_.Next();
    if (value.text != "reward" && value.text != "cost") {
      Fail(value.line,
           "values: must be reward or cost, got " + Quoted(value.text));
    }
    costs_ = value.text == "cost";
  }

  void Declare(const Token& word, Axis& axis) {
    if (axis.count > 0) {
      Fail(word.line, StrFormat("%s: given twice (first on line %d)",
                                axis.plural, axis.line));
    }
    axis.line = word.line;
    const Token first = lexer_.Peek();
    const int64_t count = internal::ParseIndex(first.text);
    if (count >= 0) {
      lexer_.Next();
      if (count < 1 || count > std::numeric_limits<int32_t>::max() - 1) {
        Fail(first.line, StrFormat("%s: needs a count from 1 to 2^31 - 2 or "
                                   "names, got ",
                                   axis.plural) +
                             Quoted(first.text));
      }
      if (!AtStatement()) {
        Fail(lexer_.Peek().line,
             StrFormat("%s: is a count or a list of names, not both; got ",
                       axis.plural) +
                 Quoted(lexer_.Peek().text) + " after the count");
      }
      axis.count = static_cast<int>(count);
    } else {
      while (!AtStatement()) {
        const Token name = lexer_.Next();
        const std::string text(name.text);
        if (text == ":") {
          Fail(name.line,
               StrFormat("':' in the list of %s: after ", axis.plural) +
                   Quoted(axis.names.empty() ? "" : axis.names.back()) +
                   "; is that a misspelt statement (discount:, values:, "
                   "states:, actions:, observations:, start:, T:, O: or R:)?");
        }
        if (axis.names.empty() && internal::ParseDecimal(text)) {
          Fail(name.line, StrFormat("%s: needs a count from 1 to 2^31 - 2 or "
                                    "names, got ",
                                    axis.plural) +
                              Quoted(text));
        }
        if ((text[0] >= '0' && text[0] <= '9') || text[0] == '+' ||
            text[0] == '-' || text[0] == '.') {
          Fail(name.line, StrFormat("%s name ", axis.noun) + Quoted(text) +
                              " begins with a digit, a sign or a point; "
                              "names cannot, so that indices stay apart");
        }
        if (text == "*") {
          Fail(name.line,
               StrFormat("'*' cannot be a %s name: it means every %s",
                         axis.noun, axis.noun));
        }
        if (!axis.index.emplace(text, static_cast<int>(axis.names.size()))
                 .second) {
          Fail(name.line, StrFormat("%s name ", axis.noun) + Quoted(text) +
                              " given twice");
        }
        axis.names.push_back(text);
      }
      if (axis.names.empty()) {
        Fail(first.line,
             StrFormat("%s: needs a count or names, got ", axis.plural) +
                 Quoted(first.text));
      }
      axis.count = static_cast<int>(axis.names.size());
    }
    if (states_.count > 0 && actions_.count > 0 &&
        (&axis == &states_ || &axis == &actions_)) {
      CheckFitsInMemory(
          static_cast<double>(states_.count) * actions_.count * 64.0, source_,
          StrFormat("%d states x %d actions", states_.count, actions_.count));
      t_rows_.resize(static_cast<size_t>(states_.count) * actions_.count);
    }
  }

  // Requires the axes a statement refers to.
  void Need(const Token& word, bool observations) {
    if (states_.count == 0 || actions_.count == 0) {
      Fail(word.line, std::string(word.text) +
                          ": before states: and actions:, which the "
                          "preamble declares first");
    }
    if (observations && observations_.count == 0 && word.text == "O") {
      Fail(word.line, "O: in a file without observations:");
    }
  }

  Range Resolve(const Axis& axis) {
    const Token token = lexer_.Next();
    if (token.text == "*") return {0, axis.count};
    const int64_t index = internal::ParseIndex(token.text);
    if (index >= 0) {
      if (index >= axis.count) {
        Fail(token.line, StrFormat("%s %lld out of range [0, %d)", axis.noun,
                                   static_cast<long long>(index), axis.count));
      }
      return {static_cast<int>(index), static_cast<int>(index) + 1};
    }
    const auto found = axis.index.find(std::string(token.text));
    if (found == axis.index.end()) {
      Fail(token.line,
           StrFormat("unknown %s ", axis.noun) + Quoted(token.text) +
               StrFormat(
                   " (expected %san index in [0, %d) or *)",
                   axis.names.empty()
                       ? ""
                       : (std::string("a ") + axis.noun + " name, ").c_str(),
                   axis.count));
    }
    return {found->second, found->second + 1};
  }

  // `count` numbers of a row or matrix, each checked as a probability when
  // `probabilities`.
  std::vector<double> Numbers(int64_t count, bool probabilities,
                              const char* what) {
    std::vector<double> values;
    values.reserve(static_cast<size_t>(std::min<int64_t>(count, 1 << 20)));
    for (int64_t k = 0; k < count; ++k) {
      const Token token = lexer_.Next();
      const std::optional<double> value = internal::ParseDecimal(token.text);
      if (!value) {
        Fail(token.line, StrFormat("expected %lld numbers (%s), got ",
                                   static_cast<long long>(count), what) +
                             Quoted(token.text) +
                             (k == 0 ? ""
                                     : StrFormat(" after %lld",
                                                 static_cast<long long>(k))));
      }
      if (probabilities) CheckProbability(token, *value);
      values.push_back(*value);
    }
    return values;
  }

  void CheckProbability(const Token& token, double p) const {
    if (p < 0.0 || p > 1.0) {
      Fail(token.line, "probability " + Quoted(token.text) + " outside [0, 1]");
    }
  }

  double Probability() {
    const Token token = lexer_.Next();
    const std::optional<double> value = internal::ParseDecimal(token.text);
    if (!value) {
      Fail(token.line, "expected a probability, got " + Quoted(token.text));
    }
    CheckProbability(token, *value);
    return *value;
  }

  double Value() {
    const Token token = lexer_.Next();
    const std::optional<double> value = internal::ParseDecimal(token.text);
    if (!value) {
      Fail(token.line, "expected a number, got " + Quoted(token.text));
    }
    return *value;
  }

  // Counts the entries a statement stores, before it stores them.
  void Grow(const Token& word, int64_t more) {
    entries_ += more;
    if (entries_ > kMaxEntries) {
      Fail(word.line,
           "the statements up to here set more than 2^31 - 1 "
           "entries, more than a model can index");
    }
    if (more > (1 << 20)) {
      CheckFitsInMemory(static_cast<double>(entries_) * kBytesPerEntry, source_,
                        "its statements");
    }
  }

  Row& TRow(int a, int s) {
    return t_rows_[static_cast<size_t>(a) * states_.count + s];
  }
  Row& ORow(int a, int next) {
    return o_rows_[static_cast<size_t>(a) * states_.count + next];
  }

  void Transition(const Token& word) {
    Need(word, false);
    const int S = states_.count;
    const Range a = Resolve(actions_);
    if (lexer_.Peek().text != ":") {
      TransitionMatrix(word, a);
      return;
    }
    lexer_.Next();
    const Range s = Resolve(states_);
    if (lexer_.Peek().text != ":") {
      std::vector<double> row;
      const bool uniform = lexer_.Peek().text == "uniform";
      if (uniform) {
        lexer_.Next();
      } else {
        row = Numbers(S, true, "a row of T, one per state");
      }
      Grow(word, static_cast<int64_t>(a.end - a.begin) * (s.end - s.begin) *
                     (uniform ? S : 1));
      for (int ai = a.begin; ai < a.end; ++ai) {
        for (int si = s.begin; si < s.end; ++si) {
          Row& target = TRow(ai, si);
          target.clear();
          for (int next = 0; next < S; ++next) {
            const double p = uniform ? 1.0 / S : row[next];
            if (p != 0.0) target.emplace_back(next, p);
          }
        }
      }
      return;
    }
    lexer_.Next();
    const Range next = Resolve(states_);
    const double p = Probability();
    Grow(word, static_cast<int64_t>(a.end - a.begin) * (s.end - s.begin) *
                   (next.end - next.begin));
    for (int ai = a.begin; ai < a.end; ++ai) {
      for (int si = s.begin; si < s.end; ++si) {
        Row& target = TRow(ai, si);
        for (int n = next.begin; n < next.end; ++n) target.emplace_back(n, p);
      }
    }
  }

  void TransitionMatrix(const Token& word, Range a) {
    const int S = states_.count;
    const std::string_view form = lexer_.Peek().text;
    std::vector<double> matrix;
    const bool identity = form == "identity";
    const bool uniform = form == "uniform";
    if (identity || uniform) {
      lexer_.Next();
    } else {
      matrix = Numbers(static_cast<int64_t>(S) * S, true,
                       "a matrix of T, one row per state");
    }
    Grow(word, static_cast<int64_t>(a.end - a.begin) *
                   (identity ? S : static_cast<int64_t>(S) * S));
    for (int ai = a.begin; ai < a.end; ++ai) {
      for (int s = 0; s < S; ++s) {
        Row& target = TRow(ai, s);
        target.clear();
        if (identity) {
          target.emplace_back(s, 1.0);
          continue;
        }
        for (int next = 0; next < S; ++next) {
          const double p =
              uniform ? 1.0 / S : matrix[static_cast<size_t>(s) * S + next];
          if (p != 0.0) target.emplace_back(next, p);
        }
      }
    }
  }

  void FirstRewardOrObservation(const Token& word) {
    if (first_reward_or_observation_line_ == 0) {
      first_reward_or_observation_line_ = word.line;
    }
    if (observations_.count > 0 && o_rows_.empty()) {
      o_rows_.resize(static_cast<size_t>(states_.count) * actions_.count);
    }
  }

  void Observation(const Token& word) {
    Need(word, true);
    FirstRewardOrObservation(word);
    const int S = states_.count;
    const int O = observations_.count;
    const Range a = Resolve(actions_);
    Range next{0, S};
    std::optional<Range> o;
    bool whole_rows = true;
    if (lexer_.Peek().text == ":") {
      lexer_.Next();
      next = Resolve(states_);
      if (lexer_.Peek().text == ":") {
        lexer_.Next();
        o = Resolve(observations_);
        whole_rows = false;
      }
    }
    const int64_t actions = a.end - a.begin;
    const int64_t next_states = next.end - next.begin;
    if (!whole_rows) {
      const double p = Probability();
      Grow(word, actions * next_states * (o->end - o->begin));
      for (int ai = a.begin; ai < a.end; ++ai) {
        for (int n = next.begin; n < next.end; ++n) {
          for (int oi = o->begin; oi < o->end; ++oi) {
            ORow(ai, n).emplace_back(oi, p);
          }
        }
      }
      return;
    }
    const bool uniform = lexer_.Peek().text == "uniform";
    std::vector<double> values;
    if (uniform) {
      lexer_.Next();
    } else {
      values = Numbers(static_cast<int64_t>(next.end - next.begin) * O, true,
                       next.end - next.begin == 1
                           ? "a row of O, one per observation"
                           : "a matrix of O, one row per state");
    }
    Grow(word, actions * next_states * O);
    for (int ai = a.begin; ai < a.end; ++ai) {
      for (int n = next.begin; n < next.end; ++n) {
        Row& target = ORow(ai, n);
        target.clear();
        for (int oi = 0; oi < O; ++oi) {
          const double p =
              uniform ? 1.0 / O
                      : values[static_cast<size_t>(n - next.begin) * O + oi];
          if (p != 0.0) target.emplace_back(oi, p);
        }
      }
    }
  }

  void SetReward(Range a, Range s, Range next, Range o, double value) {
    const auto part = [](Range range, int all) {
      return range.begin == 0 && range.end == all && all > 1 ? -1 : range.begin;
    };
    // A '*' over an axis of one entry is that entry.
    const std::array<int, 4> key = {
        part(a, actions_.count), part(s, states_.count),
        part(next, states_.count), part(o, Observations())};
    int pattern = 0;
    for (int k = 0; k < 4; ++k) pattern |= (key[k] < 0 ? 1 : 0) << k;
    reward_tables_[pattern][key] = RewardRule{value, ++order_};
  }

  int Observations() const { return std::max(1, observations_.count); }

  void Reward(const Token& word) {
    Need(word, false);
    FirstRewardOrObservation(word);
    const int S = states_.count;
    const int O = Observations();
    const Range a = Resolve(actions_);
    if (lexer_.Peek().text != ":") {
      Fail(lexer_.Peek().line,
           "expected ':' and a state after R: " + std::string(word.text) +
               "'s action, got " + Quoted(lexer_.Peek().text));
    }
    lexer_.Next();
    const Range s = Resolve(states_);
    if (lexer_.Peek().text != ":") {
      const std::vector<double> matrix =
          Numbers(static_cast<int64_t>(S) * O, false,
                  "a matrix of R, one row per next state, one value per "
                  "observation");
      for (int next = 0; next < S; ++next) {
        for (int o = 0; o < O; ++o) {
          SetReward(a, s, {next, next + 1}, {o, o + 1},
                    matrix[static_cast<size_t>(next) * O + o]);
        }
      }
      return;
    }
    lexer_.Next();
    const Range next = Resolve(states_);
    if (lexer_.Peek().text != ":") {
      const std::vector<double> row =
          Numbers(O, false, "a row of R, one value per observation");
      for (int o = 0; o < O; ++o) SetReward(a, s, next, {o, o + 1}, row[o]);
      return;
    }
    lexer_.Next();
    Range o{0, 1};
    if (observations_.count > 0) {
      o = Resolve(observations_);
    } else {
      // A file without observations may still write the '*' of one.
      const Token star = lexer_.Next();
      if (star.text != "*" && star.text != "0") {
        Fail(star.line,
             "expected * for the observation of a file without "
             "observations:, got " +
                 Quoted(star.text));
      }
    }
    SetReward(a, s, next, o, Value());
  }

  void Start(const Token& word) {
    if (states_.count == 0) {
      Fail(word.line,
           "start: before states:, which the preamble declares "
           "first");
    }
    Once(word, start_line_);
    const int S = states_.count;
    const Token first = lexer_.Peek();
    if (first.text == "uniform") {
      lexer_.Next();
      start_.assign(S, 1.0 / S);
      return;
    }
    // One word: a state (a name or an index), or the distribution of a
    // model of one state.
    std::vector<Token> words;
    while (!AtStatement()) words.push_back(lexer_.Next());
    if (words.empty()) {
      Fail(first.line, "start: needs a distribution, uniform or a state, got " +
                           Quoted(first.text));
    }
    const bool names =
        std::all_of(words.begin(), words.end(), [](const Token& t) {
          return !internal::ParseDecimal(t.text).has_value();
        });
    const bool one_state = words.size() == 1 &&
                           internal::ParseIndex(words[0].text) >= 0 &&
                           internal::ParseIndex(words[0].text) < S &&
                           !(S == 1 && words[0].text == "1");
    if (names || one_state) {
      StartStates(words, true);
      return;
    }
    if (static_cast<int>(words.size()) != S) {
      Fail(first.line, StrFormat("start: has %zu numbers for %d states (a "
                                 "distribution has one per state)",
                                 words.size(), S));
    }
    start_.assign(S, 0.0);
    for (int s = 0; s < S; ++s) {
      const std::optional<double> p = internal::ParseDecimal(words[s].text);
      if (!p) {
        Fail(words[s].line,
             "expected a start probability, got " + Quoted(words[s].text));
      }
      CheckProbability(words[s], *p);
      start_[s] = *p;
    }
  }

  void StartList(const Token& word, bool include) {
    if (states_.count == 0) {
      Fail(word.line,
           "start: before states:, which the preamble declares "
           "first");
    }
    Once(word, start_line_);
    std::vector<Token> words;
    while (!AtStatement()) words.push_back(lexer_.Next());
    if (words.empty()) {
      Fail(word.line, std::string("start ") +
                          (include ? "include" : "exclude") +
                          ": needs at least one state");
    }
    StartStates(words, include);
  }

  // Uniform over the states listed (include) or over the others (exclude).
  void StartStates(const std::vector<Token>& words, bool include) {
    const int S = states_.count;
    std::vector<uint8_t> listed(S, 0);
    for (const Token& token : words) {
      int s = -1;
      const int64_t index = internal::ParseIndex(token.text);
      if (index >= 0 && index < S) {
        s = static_cast<int>(index);
      } else if (const auto found = states_.index.find(std::string(token.text));
                 found != states_.index.end()) {
        s = found->second;
      } else {
        Fail(token.line, "unknown start state " + Quoted(token.text) +
                             StrFormat(" (expected a state name or an index "
                                       "in [0, %d))",
                                       S));
      }
      listed[s] = 1;
    }
    int chosen = 0;
    for (int s = 0; s < S; ++s) chosen += listed[s] == include ? 1 : 0;
    if (chosen == 0) {
      Fail(words.front().line, "start exclude: leaves no state to start in");
    }
    start_.assign(S, 0.0);
    for (int s = 0; s < S; ++s) {
      if (listed[s] == include) start_[s] = 1.0 / chosen;
    }
  }

  // The entries of a row, the last value set for each column, in column
  // order, zeros dropped.
  static Row Resolved(const Row& row) {
    Row sorted = row;
    std::stable_sort(
        sorted.begin(), sorted.end(),
        [](const auto& x, const auto& y) { return x.first < y.first; });
    Row out;
    for (size_t k = 0; k < sorted.size(); ++k) {
      if (k + 1 < sorted.size() && sorted[k + 1].first == sorted[k].first) {
        continue;
      }
      if (sorted[k].second != 0.0) out.push_back(sorted[k]);
    }
    return out;
  }

  double RewardOf(int a, int s, int next, int o) const {
    const RewardRule* last = nullptr;
    for (int pattern = 0; pattern < 16; ++pattern) {
      const RewardTable& table = reward_tables_[pattern];
      if (table.empty()) continue;
      std::array<int, 4> key = {a, s, next, o};
      for (int k = 0; k < 4; ++k) {
        if (pattern & (1 << k)) key[k] = -1;
      }
      const auto found = table.find(key);
      if (found != table.end() &&
          (last == nullptr || found->second.order > last->order)) {
        last = &found->second;
      }
    }
    return last == nullptr ? 0.0 : last->value;
  }

  // r(s, a, s'): its expectation over the observation where it depends on
  // it.
  double ExpectedReward(int a, int s, int next) const {
    const int O = Observations();
    const double first = RewardOf(a, s, next, 0);
    bool depends = false;
    for (int o = 1; o < O && !depends; ++o) {
      depends = RewardOf(a, s, next, o) != first;
    }
    double reward = first;
    if (depends) {
      const Row row = Resolved(
          o_rows_.empty()
              ? Row{}
              : o_rows_[static_cast<size_t>(a) * states_.count + next]);
      double sum = 0.0;
      reward = 0.0;
      for (const auto& [o, p] : row) {
        sum += p;
        reward += p * RewardOf(a, s, next, o);
      }
      if (!(std::abs(sum - 1.0) <= tolerance_)) {
        throw ProbabilitySumError(StrFormat(
            "%s: R of action %s in state %s to %s depends on the observation, "
            "but its row O: %s : %s sums to %s, not 1 (tolerance %s)",
            source_.c_str(), Name(actions_, a).c_str(),
            Name(states_, s).c_str(), Name(states_, next).c_str(),
            Name(actions_, a).c_str(), Name(states_, next).c_str(),
            FormatNumber(sum).c_str(), FormatNumber(tolerance_).c_str()));
      }
    }
    // 0 - cost, not -cost: a cost of 0 is a reward of +0, which every writer
    // leaves out or writes as 0, so that round trips keep the same bits.
    return costs_ ? 0.0 - reward : reward;
  }

  static std::string Name(const Axis& axis, int k) {
    return axis.names.empty() ? std::to_string(k) : axis.names[k];
  }

  ModelFile Build() {
    if (states_.count == 0 || actions_.count == 0) {
      Fail(std::string("no ") + (states_.count == 0 ? "states:" : "actions:") +
           " line; a Cassandra file declares its states: and actions: "
           "first");
    }
    const int S = states_.count;
    const int A = actions_.count;
    std::vector<Row> rows(static_cast<size_t>(S) * A);
    for (size_t r = 0; r < rows.size(); ++r) {
      rows[r] = Resolved(t_rows_[r]);
      Row().swap(t_rows_[r]);
    }
    MdpBuilder builder(S, A);
    builder.SetContext(source_);
    builder.SetRowSumTolerance(tolerance_);
    // A state that stays put under every action, with reward 0.
    std::vector<uint8_t> terminal(S, 1);
    for (int s = 0; s < S; ++s) {
      for (int a = 0; a < A && terminal[s]; ++a) {
        const Row& row = rows[static_cast<size_t>(a) * S + s];
        terminal[s] = row.size() == 1 && row[0].first == s &&
                      std::abs(row[0].second - 1.0) <= tolerance_ &&
                      ExpectedReward(a, s, s) == 0.0;
      }
      if (terminal[s]) builder.SetTerminal(s);
    }
    for (int a = 0; a < A; ++a) {
      for (int s = 0; s < S; ++s) {
        if (terminal[s]) continue;
        for (const auto& [next, p] : rows[static_cast<size_t>(a) * S + s]) {
          builder.AddTransition(s, a, next, p, ExpectedReward(a, s, next));
        }
      }
    }
    if (!start_.empty()) builder.SetStartDistribution(start_);
    if (!states_.names.empty()) builder.SetStateNames(states_.names);
    if (!actions_.names.empty()) builder.SetActionNames(actions_.names);
    std::vector<std::string> warnings;
    if (observations_.count > 0) {
      warnings.push_back(StrFormat(
          "%s: a POMDP: its %s are ignored and the states taken as observed "
          "(the underlying MDP)%s",
          source_.c_str(),
          internal::Counted(observations_.count, "observation").c_str(),
          first_reward_or_observation_line_ > 0
              ? "; rewards that depend on the observation count at their "
                "expectation under O"
              : ""));
    }
    if (costs_) {
      warnings.push_back(source_ +
                         ": values: cost, so the rewards are the costs "
                         "negated (a value is minus an expected cost)");
    }
    return ModelFile(std::move(builder).Build(), discount_,
                     std::move(warnings));
  }

  Lexer lexer_;
  const std::string& source_;
  double tolerance_;
  Axis states_{"state", "states"};
  Axis actions_{"action", "actions"};
  Axis observations_{"observation", "observations"};
  std::optional<double> discount_;
  bool costs_ = false;
  int discount_line_ = 0;
  int values_line_ = 0;
  int start_line_ = 0;
  int first_reward_or_observation_line_ = 0;
  std::vector<double> start_;
  std::vector<Row> t_rows_;  // index a * S + s
  std::vector<Row> o_rows_;  // index a * S + s'
  std::array<RewardTable, 16> reward_tables_;
  int64_t order_ = 0;
  int64_t entries_ = 0;
};

// A name the format reads back as itself: one word, not starting like a
// number, not a word the format gives a meaning to.
bool WritableName(const std::string& name) {
  if (name.empty() || name == "*" || name == "uniform" || name == "identity" ||
      name == "include" || name == "exclude" || IsKeyword(name)) {
    return false;
  }
  const char first = name[0];
  if ((first >= '0' && first <= '9') || first == '+' || first == '-' ||
      first == '.') {
    return false;
  }
  return std::none_of(name.begin(), name.end(), [](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' ||
           c == '\v' || c == ':' || c == '#';
  });
}

// The names of `count` entries if every one can be written and they are
// distinct, else none.
std::vector<std::string> WritableNames(int count,
                                       std::string (Mdp::*name)(int) const,
                                       const Mdp& mdp, const char* plural,
                                       std::vector<std::string>* warnings) {
  std::vector<std::string> names;
  std::unordered_set<std::string> seen;
  for (int k = 0; k < count; ++k) {
    std::string text = (mdp.*name)(k);
    if (!WritableName(text) || !seen.insert(text).second) {
      if (warnings != nullptr) {
        warnings->push_back(StrFormat(
            "the %s are written as indices: %s cannot be a name in the "
            "Cassandra format (one word, unique, not starting with a digit, "
            "a sign or a point)",
            plural, internal::QuotedField(text).c_str()));
      }
      return {};
    }
    names.push_back(std::move(text));
  }
  return names;
}

}  // namespace

ModelFile ParseCassandra(std::string_view text, const std::string& source,
                         double row_sum_tolerance) {
  // A binary file fails at its first control byte, not at a token made of
  // bytes that means nothing.
  const size_t control = internal::FindControlByte(text);
  if (control != std::string_view::npos) {
    throw InvalidInput(StrFormat(
        "%s:%zu: byte 0x%02x is a control code; a Cassandra file is text",
        source.c_str(),
        std::count(text.begin(), text.begin() + control, '\n') + size_t{1},
        static_cast<unsigned char>(text[control])));
  }
  return Parser(WithoutByteOrderMark(text), source, row_sum_tolerance).Parse();
}

ModelFile ReadCassandra(const std::string& path, double row_sum_tolerance) {
  return ParseCassandra(ReadTextFile(path, "MDP"), path, row_sum_tolerance);
}

std::string WriteCassandra(const Mdp& mdp, double discount,
                           std::vector<std::string>* warnings) {
  internal::CheckEveryActionAvailable(mdp, "Cassandra");
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  const std::vector<std::string> states =
      WritableNames(S, &Mdp::state_name, mdp, "states", warnings);
  const std::vector<std::string> actions =
      WritableNames(A, &Mdp::action_name, mdp, "actions", warnings);
  const auto state = [&](int s) {
    return states.empty() ? std::to_string(s) : states[s];
  };
  const auto action = [&](int a) {
    return actions.empty() ? std::to_string(a) : actions[a];
  };
  std::string out = "discount: " + ExactNumber(discount) + "\nvalues: reward\n";
  const auto declare = [&](const char* key,
                           const std::vector<std::string>& names, int count) {
    out += key;
    out += ":";
    if (names.empty()) {
      out += " " + std::to_string(count);
    } else {
      for (const std::string& name : names) out += " " + name;
    }
    out += "\n";
  };
  declare("states", states, S);
  declare("actions", actions, A);
  const std::span<const double> start = mdp.start_distribution();
  const auto sure = std::find(start.begin(), start.end(), 1.0);
  if (sure != start.end()) {
    out += "start: " + state(static_cast<int>(sure - start.begin())) + "\n";
  } else {
    out += "start:";
    for (const double p : start) out += " " + ExactNumber(p);
    out += "\n";
  }
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) {
      out += "T: * : " + state(s) + " : " + state(s) + " 1.0\n";
    }
  }
  std::string rewards;
  for (int a = 0; a < A; ++a) {
    for (int s = 0; s < S; ++s) {
      const int64_t row = mdp.row(s, a);
      for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
           ++k) {
        const std::string where =
            action(a) + " : " + state(s) + " : " + state(mdp.next_states()[k]);
        out += "T: " + where + " " + ExactNumber(mdp.probabilities()[k]) + "\n";
        if (mdp.rewards()[k] != 0.0) {
          rewards +=
              "R: " + where + " : * " + ExactNumber(mdp.rewards()[k]) + "\n";
        }
      }
    }
  }
  return out + rewards;
}

}  // namespace bellman
