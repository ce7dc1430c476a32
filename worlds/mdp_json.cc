#include "bellman/worlds/mdp_json.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/read_file.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/worlds/text_fields.h"

namespace bellman {
namespace {

using Json = nlohmann::json;

constexpr int kMaxCount = std::numeric_limits<int32_t>::max();

// A JSON value as a message quotes it, cut short when long.
std::string Quote(const Json& value) { return internal::QuotedJson(value); }

// Builds the same tree as Json::parse, with two differences that matter for
// error messages: a number too large for a double is reported with its line and
// column (nlohmann's DOM parser drops the position of that error), and a key
// repeated in one object is an error (nlohmann keeps the last value silently).
class TreeBuilder : public nlohmann::json_sax<Json> {
 public:
  // `root_name` starts the path of a duplicate key ("P" gives P[3][1]); empty,
  // the path starts with the first key ("transitions[3]").
  TreeBuilder(std::string_view text, const std::string& source,
              std::string root_name)
      : text_(text), source_(source), root_name_(std::move(root_name)) {}

  Json Take() && { return std::move(root_); }

  bool null() override { return Add(nullptr); }
  bool boolean(bool value) override { return Add(value); }
  bool number_integer(number_integer_t value) override { return Add(value); }
  bool number_unsigned(number_unsigned_t value) override { return Add(value); }
  bool number_float(number_float_t value, const string_t& /*text*/) override {
    return Add(value);
  }
  bool string(string_t& value) override { return Add(std::move(value)); }
  // Only binary formats (CBOR, ...) produce these; the interface requires it.
  bool binary(binary_t& value) override {
    return Add(Json::binary(std::move(value)));
  }
  bool start_object(std::size_t /*size*/) override {
    return Open(Json::object());
  }
  bool key(string_t& key) override {
    if (open_.back()->contains(key)) {
      const std::string path = PathOfInnermost();
      throw InvalidInput(internal::StrFormat(
          "%s: %sduplicate key \"%s\"", source_.c_str(),
          path.empty() ? "" : (path + ": ").c_str(), key.c_str()));
    }
    keys_.back() = std::move(key);
    return true;
  }
  bool end_object() override { return Close(); }
  bool start_array(std::size_t /*size*/) override {
    return Open(Json::array());
  }
  bool end_array() override { return Close(); }

  bool parse_error(std::size_t position, const std::string& token,
                   const nlohmann::detail::exception& error) override {
    // `position` counts the bytes read, so it is the 1-based offset of the byte
    // that failed; for a number overflow (id 406) that is the last byte of the
    // number, and the message is clearer pointing at its first.
    constexpr int kNumberOverflow = 406;
    size_t offset = position > 0 ? position - 1 : 0;
    if (error.id == kNumberOverflow && offset + 1 >= token.size()) {
      offset = offset + 1 - token.size();
    }
    offset = std::min(offset, text_.size());
    const std::string_view before = text_.substr(0, offset);
    const size_t line = std::count(before.begin(), before.end(), '\n') + 1;
    const size_t line_start = before.rfind('\n');
    const size_t column =
        line_start == std::string_view::npos ? offset + 1 : offset - line_start;

    // nlohmann's message is "[json.exception.parse_error.101] parse error at
    // line 1, column 5: <what went wrong>"; keep what went wrong.
    std::string what = error.what();
    const size_t tag_end = what.find("] ");
    if (tag_end != std::string::npos) what.erase(0, tag_end + 2);
    if (what.rfind("parse error", 0) == 0) {
      const size_t colon = what.find(": ");
      if (colon != std::string::npos) what.erase(0, colon + 2);
    }
    throw InvalidInput(internal::StrFormat("%s:%zu:%zu: not valid JSON: %s",
                                           source_.c_str(), line, column,
                                           what.c_str()));
  }

 private:
  // Puts `value` where the parser is: the root, the next element of the
  // innermost array, or the innermost object under the last key read.
  Json* Place(Json value) {
    if (open_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    Json& container = *open_.back();
    if (container.is_array()) {
      container.push_back(std::move(value));
      return &container.back();
    }
    Json& slot = container[keys_.back()];
    slot = std::move(value);
    return &slot;
  }
  bool Add(Json value) {
    Place(std::move(value));
    return true;
  }
  // Pointers into the tree stay valid: only the innermost open container grows,
  // and std::map nodes do not move.
  bool Open(Json container) {
    open_.push_back(Place(std::move(container)));
    keys_.emplace_back();
    return true;
  }
  bool Close() {
    open_.pop_back();
    keys_.pop_back();
    return true;
  }

  std::string PathOfInnermost() const {
    std::string path = root_name_;
    for (size_t i = 0; i + 1 < open_.size(); ++i) {
      // A key repeated deep down keeps the message one short line.
      if (path.size() > internal::kMaxQuoted) {
        path += "...";
        break;
      }
      const std::string step = open_[i]->is_array()
                                   ? std::to_string(open_[i]->size() - 1)
                                   : keys_[i];
      path += path.empty() && open_[i]->is_object() ? step : "[" + step + "]";
    }
    return path;
  }

  std::string_view text_;
  const std::string& source_;
  std::string root_name_;
  Json root_;
  std::vector<Json*> open_;  // the containers being filled, outermost first
  std::vector<std::string> keys_;  // per open container, its last key
};

Json ParseTree(std::string_view text, const std::string& source,
               std::string root_name) {
  // nlohmann skips a byte order mark too, but counts it in the columns.
  text = WithoutByteOrderMark(text);
  TreeBuilder builder(text, source, std::move(root_name));
  Json::sax_parse(text.begin(), text.end(), &builder);
  return std::move(builder).Take();
}

// Checks of values in one file; every failure names the file.
class Checker {
 public:
  explicit Checker(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& message) const {
    throw InvalidInput(source_ + ": " + message);
  }

  // An index in [0, end): 3 or 3.0, not 3.5. `what` names it within `place`.
  int Index(const Json& value, int end, const std::string& place,
            const char* what) const {
    bool integral = value.is_number_integer();
    bool in_range = false;
    if (value.is_number_unsigned()) {
      in_range = value.get<uint64_t>() < static_cast<uint64_t>(end);
    } else if (value.is_number_integer()) {
      const int64_t i = value.get<int64_t>();
      in_range = i >= 0 && i < end;
    } else if (value.is_number_float()) {
      const double x = value.get<double>();
      integral = std::floor(x) == x;
      in_range = x >= 0 && x < end;
    }
    if (!integral) {
      Fail(internal::StrFormat("%s: %s must be an integer, got %s",
                               place.c_str(), what, Quote(value).c_str()));
    }
    if (!in_range) {
      Fail(internal::StrFormat("%s: %s %s out of range [0, %d)", place.c_str(),
                               what, Quote(value).c_str(), end));
    }
    return static_cast<int>(value.get<double>());
  }

  double Probability(const Json& value, const std::string& place) const {
    if (value.is_number()) {
      const double p = value.get<double>();
      if (p >= 0.0 && p <= 1.0) return p;
    }
    Fail(internal::StrFormat(
        "%s: probability must be a number in [0, 1], got %s", place.c_str(),
        Quote(value).c_str()));
  }

  // The parser refuses numbers that overflow a double, so any number is finite.
  double Number(const Json& value, const std::string& place,
                const char* what) const {
    if (!value.is_number()) {
      Fail(internal::StrFormat("%s: %s must be a number, got %s", place.c_str(),
                               what, Quote(value).c_str()));
    }
    return value.get<double>();
  }

  // "states" or "actions": an integer in [1, 2^31).
  int Count(const Json& document, const char* key) const {
    const auto it = document.find(key);
    if (it == document.end()) Fail(internal::StrFormat("missing \"%s\"", key));
    const Json& value = *it;
    const bool positive_integer =
        value.is_number() &&
        std::floor(value.get<double>()) == value.get<double>() &&
        value.get<double>() >= 1.0;
    if (!positive_integer) {
      Fail(internal::StrFormat("\"%s\" must be a positive integer, got %s", key,
                               Quote(value).c_str()));
    }
    if (value.get<double>() > kMaxCount) {
      Fail(internal::StrFormat(
          "\"%s\" is %s, more than the %d a model can index", key,
          Quote(value).c_str(), kMaxCount));
    }
    return static_cast<int>(value.get<double>());
  }

  // An array of `size` strings (one per `per`) under `key`, or nothing if
  // absent.
  std::vector<std::string> Names(const Json& document, const char* key,
                                 int size, const char* per) const {
    const auto it = document.find(key);
    if (it == document.end()) return {};
    if (!it->is_array() || it->size() != static_cast<size_t>(size)) {
      Fail(internal::StrFormat(
          "\"%s\" must be an array of strings, one per %s (%d), got %s", key,
          per, size, Quote(*it).c_str()));
    }
    std::vector<std::string> names;
    names.reserve(size);
    for (size_t i = 0; i < it->size(); ++i) {
      const Json& name = (*it)[i];
      if (!name.is_string()) {
        Fail(internal::StrFormat("%s[%zu] must be a string, got %s", key, i,
                                 Quote(name).c_str()));
      }
      const std::string& text = name.get_ref<const std::string&>();
      // A name is how a policy file and a table pick an entry: it must be
      // one, and printable.
      if (text.empty() ||
          internal::FindControlByte(text) != std::string_view::npos ||
          text.find_first_of("\n\r\t\f\v") != std::string::npos) {
        Fail(internal::StrFormat(
            "%s[%zu] must be a name, not empty and without control codes, "
            "got %s",
            key, i, Quote(name).c_str()));
      }
      names.push_back(text);
    }
    std::map<std::string_view, size_t> first_of;
    for (size_t i = 0; i < names.size(); ++i) {
      const auto [first, added] = first_of.emplace(names[i], i);
      if (!added) {
        Fail(internal::StrFormat("\"%s\": %s given twice (entries %zu and %zu)",
                                 key, Quote((*it)[i]).c_str(), first->second,
                                 i));
      }
    }
    return names;
  }

  // A key of a Gym table: the decimal index ("0", "12"; not "012" or "-1") of a
  // state or action in [0, end). `why` says where `end` comes from.
  int KeyIndex(const std::string& key, int end, const std::string& place,
               const char* what, const char* why) const {
    const bool decimal =
        !key.empty() && key.size() <= 10 &&
        std::all_of(key.begin(), key.end(),
                    [](char c) { return c >= '0' && c <= '9'; }) &&
        (key == "0" || key[0] != '0');
    if (!decimal) {
      Fail(internal::StrFormat(
          "%s: %s key \"%s\" is not an index (\"0\", \"1\", ...)",
          place.c_str(), what, key.c_str()));
    }
    const int64_t index = std::stoll(key);
    if (index >= end) {
      Fail(internal::StrFormat(
          "%s: %s key \"%s\" out of range: expected \"0\" .. \"%d\" (%s)",
          place.c_str(), what, key.c_str(), end - 1, why));
    }
    return static_cast<int>(index);
  }

 private:
  const std::string& source_;
};

// The builder checks the size before a context can be set; this puts the file
// in front of that message too.
MdpBuilder NewBuilder(int num_states, int num_actions,
                      const std::string& source) {
  try {
    return MdpBuilder(num_states, num_actions);
  } catch (const InvalidInput& error) {
    throw InvalidInput(source + ": " + error.what());
  }
}

constexpr const char* kKnownKeys[] = {
    "states",      "actions",      "transitions",       "terminal", "start",
    "state_names", "action_names", "available_actions", "discount"};

// "available_actions": per state, its actions in increasing order, each given
// by index or by a name of "action_names", none twice; empty when the key is
// absent (every action available everywhere).
std::vector<std::vector<int>> AvailableActions(
    const Json& document, const Checker& check, int num_states, int num_actions,
    const std::vector<std::string>& action_names) {
  const auto it = document.find("available_actions");
  if (it == document.end()) return {};
  if (!it->is_array() || it->size() != static_cast<size_t>(num_states)) {
    check.Fail(internal::StrFormat(
        "\"available_actions\" must be an array of action lists, one per state "
        "(%d), got %s",
        num_states, Quote(*it).c_str()));
  }
  std::vector<std::vector<int>> available(num_states);
  // (action, position in the list), sorted to find a repeat in O(k log k).
  std::vector<std::pair<int, size_t>> listed;
  for (int s = 0; s < num_states; ++s) {
    const Json& list = (*it)[s];
    const std::string place = internal::StrFormat("available_actions[%d]", s);
    if (!list.is_array()) {
      check.Fail(place +
                 " must be an array of actions (indices or names), got " +
                 Quote(list));
    }
    for (size_t i = 0; i < list.size(); ++i) {
      const Json& entry = list[i];
      const std::string entry_place =
          internal::StrFormat("%s[%zu]", place.c_str(), i);
      int a = -1;
      if (entry.is_string()) {
        const auto name = std::find(action_names.begin(), action_names.end(),
                                    entry.get<std::string>());
        if (name == action_names.end()) {
          check.Fail(internal::StrFormat(
              "%s: %s is not an action name%s", entry_place.c_str(),
              Quote(entry).c_str(),
              action_names.empty() ? " (the file has no \"action_names\")"
                                   : ""));
        }
        a = static_cast<int>(name - action_names.begin());
      } else {
        a = check.Index(entry, num_actions, entry_place, "action");
      }
      listed.emplace_back(a, i);
    }
    std::sort(listed.begin(), listed.end());
    for (size_t k = 0; k < listed.size(); ++k) {
      if (k > 0 && listed[k].first == listed[k - 1].first) {
        check.Fail(internal::StrFormat(
            "%s[%zu]: action %d is listed twice", place.c_str(),
            std::max(listed[k].second, listed[k - 1].second), listed[k].first));
      }
      available[s].push_back(listed[k].first);
    }
    listed.clear();
  }
  return available;
}

// The optional "discount": a number in [0, 1], as a Cassandra file's.
std::optional<double> DiscountOf(const Json& document, const Checker& check) {
  const auto discount = document.find("discount");
  if (discount == document.end()) return std::nullopt;
  if (!discount->is_number() || !(discount->get<double>() >= 0.0) ||
      !(discount->get<double>() <= 1.0)) {
    check.Fail("\"discount\" must be a number in [0, 1], got " +
               Quote(*discount));
  }
  return discount->get<double>();
}

Mdp BuildFromDocument(const Json& document, const std::string& source,
                      double row_sum_tolerance) {
  const Checker check(source);
  if (!document.is_object()) {
    check.Fail(
        "the top level must be an object {\"states\": ..., \"actions\": ..., "
        "\"transitions\": [...]}, got " +
        Quote(document));
  }
  for (const auto& item : document.items()) {
    if (std::find(std::begin(kKnownKeys), std::end(kKnownKeys), item.key()) ==
        std::end(kKnownKeys)) {
      std::string known;
      for (const char* key : kKnownKeys)
        known += (known.empty() ? "" : ", ") + std::string(key);
      check.Fail(
          internal::StrFormat("unknown key \"%s\" (the known keys are %s)",
                              item.key().c_str(), known.c_str()));
    }
  }
  const int num_states = check.Count(document, "states");
  const int num_actions = check.Count(document, "actions");
  std::vector<std::string> action_names =
      check.Names(document, "action_names", num_actions, "action");

  const auto transitions = document.find("transitions");
  if (transitions == document.end()) check.Fail("missing \"transitions\"");
  if (!transitions->is_array()) {
    check.Fail("\"transitions\" must be an array of [s, a, s2, p, r], got " +
               Quote(*transitions));
  }
  const auto terminal = document.find("terminal");
  if (terminal != document.end() && !terminal->is_array()) {
    check.Fail("\"terminal\" must be an array of state indices, got " +
               Quote(*terminal));
  }

  // The builder allocates its S*A rows before it looks at one. Up to this many
  // it may, and its message names the missing state and action; beyond, a file
  // whose transitions cannot cover every row is refused before that allocation.
  constexpr int64_t kRowsLeftToBuilder = int64_t{1} << 20;
  const int64_t num_rows = static_cast<int64_t>(num_states) * num_actions;
  const int64_t terminal_entries =
      terminal == document.end() ? 0 : static_cast<int64_t>(terminal->size());
  const std::vector<std::vector<int>> available =
      AvailableActions(document, check, num_states, num_actions, action_names);
  int64_t rows_needed =
      (num_states - std::min<int64_t>(num_states, terminal_entries)) *
      num_actions;
  if (!available.empty()) {
    // At most this many pairs are available: the lists of the states.
    rows_needed = 0;
    for (const std::vector<int>& actions : available) {
      rows_needed += static_cast<int64_t>(actions.size());
    }
    rows_needed -=
        std::min<int64_t>(rows_needed, terminal_entries * num_actions);
  }
  if (num_rows > kRowsLeftToBuilder &&
      rows_needed > static_cast<int64_t>(transitions->size())) {
    check.Fail(internal::StrFormat(
        "%d states x %d actions need at least %lld transitions "
        "(one per action of each non-terminal state), found %zu",
        num_states, num_actions, static_cast<long long>(rows_needed),
        transitions->size()));
  }

  MdpBuilder builder = NewBuilder(num_states, num_actions, source);
  builder.SetContext(source);
  builder.SetRowSumTolerance(row_sum_tolerance);
  std::vector<uint8_t> is_terminal(num_states, 0);
  if (terminal != document.end()) {
    for (size_t i = 0; i < terminal->size(); ++i) {
      const int s =
          check.Index((*terminal)[i], num_states,
                      internal::StrFormat("terminal[%zu]", i), "state");
      is_terminal[s] = 1;
      builder.SetTerminal(s);
    }
  }

  // The probabilities of each listed action of a terminal state, by row
  // a * S + s: few, so a map.
  std::map<int64_t, double> terminal_loop_sums;
  const auto builder_row = [num_states](int s, int a) {
    return static_cast<int64_t>(a) * num_states + s;
  };
  builder.Reserve(static_cast<int64_t>(transitions->size()));
  for (size_t k = 0; k < transitions->size(); ++k) {
    const Json& transition = (*transitions)[k];
    const std::string place = internal::StrFormat("transitions[%zu]", k);
    if (!transition.is_array() || transition.size() != 5) {
      check.Fail(place +
                 " must be an array of 5 numbers [s, a, s2, p, r], got " +
                 Quote(transition));
    }
    const int s = check.Index(transition[0], num_states, place, "state");
    const int a = check.Index(transition[1], num_actions, place, "action");
    const int next_state =
        check.Index(transition[2], num_states, place, "next state");
    const double p = check.Probability(transition[3], place);
    const double r = check.Number(transition[4], place, "reward");
    if (is_terminal[s]) {
      // Tools without a terminal flag write the absorbing loop out; it says
      // what "terminal" says, so it is checked and left out.
      if (next_state != s || r != 0.0) {
        check.Fail(internal::StrFormat(
            "%s: state %d is terminal; a terminal state is absorbing and may "
            "list only its self-loop with reward 0, not %s",
            place.c_str(), s,
            next_state != s
                ? internal::StrFormat("a move to state %d", next_state).c_str()
                : ("reward " + internal::FormatNumber(r)).c_str()));
      }
      terminal_loop_sums[builder_row(s, a)] += p;
      continue;
    }
    if (!available.empty() &&
        !std::binary_search(available[s].begin(), available[s].end(), a)) {
      check.Fail(internal::StrFormat(
          "%s: action %d is not available in state %d (available_actions[%d]), "
          "so it can have no transitions",
          place.c_str(), a, s, s));
    }
    builder.AddTransition(s, a, next_state, p, r);
  }
  for (const auto& [row, sum] : terminal_loop_sums) {
    builder.CheckRowSum(static_cast<int>(row % num_states),
                        static_cast<int>(row / num_states), sum);
  }

  const auto start = document.find("start");
  if (start != document.end()) {
    if (!start->is_array() ||
        start->size() != static_cast<size_t>(num_states)) {
      check.Fail(internal::StrFormat(
          "\"start\" must be an array of probabilities, one per "
          "state (%d), got %s",
          num_states, Quote(*start).c_str()));
    }
    std::vector<double> rho(num_states);
    for (int s = 0; s < num_states; ++s) {
      rho[s] =
          check.Probability((*start)[s], internal::StrFormat("start[%d]", s));
    }
    builder.SetStartDistribution(std::move(rho));
  }
  builder.SetStateNames(
      check.Names(document, "state_names", num_states, "state"));
  builder.SetActionNames(std::move(action_names));
  for (int s = 0; s < static_cast<int>(available.size()); ++s) {
    auto listed = available[s].begin();
    for (int a = 0; a < num_actions; ++a) {
      if (listed != available[s].end() && *listed == a) {
        ++listed;
      } else {
        builder.SetUnavailable(s, a);
      }
    }
  }
  return std::move(builder).Build();
}

}  // namespace

namespace internal {

Json ParseJsonTree(std::string_view text, const std::string& source) {
  return ParseTree(text, source, "");
}

}  // namespace internal

ModelFile ParseMdpJsonFile(std::string_view text, const std::string& source,
                           double row_sum_tolerance) {
  const Json document = ParseTree(text, source, "");
  Mdp mdp = BuildFromDocument(document, source, row_sum_tolerance);
  return ModelFile(std::move(mdp), DiscountOf(document, Checker(source)), {});
}

Mdp ParseMdpJson(std::string_view text, const std::string& source,
                 double row_sum_tolerance) {
  return ParseMdpJsonFile(text, source, row_sum_tolerance).mdp;
}

ModelFile ReadMdpJsonFile(const std::string& path, double row_sum_tolerance) {
  return ParseMdpJsonFile(ReadTextFile(path, "MDP"), path, row_sum_tolerance);
}

Mdp ReadMdpJson(const std::string& path, double row_sum_tolerance) {
  return ReadMdpJsonFile(path, row_sum_tolerance).mdp;
}

Mdp ParseGymJson(std::string_view text, const std::string& source,
                 double row_sum_tolerance) {
  const Json table = ParseTree(text, source, "P");
  const Checker check(source);
  if (!table.is_object() || table.empty()) {
    check.Fail(
        "the top level must be an object of states {\"0\": {\"0\": [[p, s2, "
        "r, done], ...], ...}, ...} (Gymnasium's env.unwrapped.P), got " +
        Quote(table));
  }
  if (table.size() > static_cast<size_t>(kMaxCount)) {
    check.Fail(
        internal::StrFormat("%zu states, more than the %d a model can index",
                            table.size(), kMaxCount));
  }
  const int num_states = static_cast<int>(table.size());
  // Keys are unique and each below S, so all of 0 .. S-1 are there.
  std::vector<const Json*> actions_of(num_states);
  for (const auto& item : table.items()) {
    actions_of[check.KeyIndex(item.key(), num_states, "P", "state",
                              "one key per state")] = &item.value();
  }

  const Json& first = *actions_of[0];
  if (!first.is_object() || first.empty()) {
    check.Fail(
        "P[0] must be an object of actions {\"0\": [[p, s2, r, done], ...], "
        "...}, got " +
        Quote(first));
  }
  if (first.size() > static_cast<size_t>(kMaxCount)) {
    check.Fail(internal::StrFormat(
        "P[0] has %zu actions, more than a model can index", first.size()));
  }
  const int num_actions = static_cast<int>(first.size());

  // Outcome lists in the builder's row order, a * S + s.
  std::vector<const Json*> outcomes_of(static_cast<size_t>(num_states) *
                                       num_actions);
  for (int s = 0; s < num_states; ++s) {
    const Json& actions = *actions_of[s];
    const std::string place = internal::StrFormat("P[%d]", s);
    if (!actions.is_object() ||
        actions.size() != static_cast<size_t>(num_actions)) {
      check.Fail(internal::StrFormat(
          "%s must be an object of actions like P[0] (every state "
          "needs the same actions; P[0] has %d), got %s",
          place.c_str(), num_actions, Quote(actions).c_str()));
    }
    for (const auto& item : actions.items()) {
      const int a = check.KeyIndex(item.key(), num_actions, place, "action",
                                   "the actions of P[0]");
      outcomes_of[static_cast<size_t>(a) * num_states + s] = &item.value();
    }
  }

  struct Outcome {
    int s;
    int a;
    int next_state;
    double p;
    double r;
    bool terminated;
  };
  std::vector<Outcome> outcomes_in_row_order;
  // A state ends the episode when each of its actions has an outcome, and each
  // of its outcomes that can happen (p > 0) is terminated with reward 0: its
  // value is 0 under Gymnasium's backup, as a terminal state's is.
  std::vector<uint8_t> ends_episode(num_states, 1);
  for (int a = 0; a < num_actions; ++a) {
    for (int s = 0; s < num_states; ++s) {
      const Json& outcomes =
          *outcomes_of[static_cast<size_t>(a) * num_states + s];
      if (!outcomes.is_array()) {
        check.Fail(internal::StrFormat(
            "P[%d][%d] must be an array of outcomes [p, s2, r, done], "
            "got %s",
            s, a, Quote(outcomes).c_str()));
      }
      bool can_happen = false;
      for (size_t k = 0; k < outcomes.size(); ++k) {
        const Json& outcome = outcomes[k];
        const std::string place =
            internal::StrFormat("P[%d][%d][%zu]", s, a, k);
        if (!outcome.is_array() || outcome.size() != 4) {
          check.Fail(place + " must be an array [p, s2, r, done], got " +
                     Quote(outcome));
        }
        const double p = check.Probability(outcome[0], place);
        const int next_state =
            check.Index(outcome[1], num_states, place, "next state");
        const double r = check.Number(outcome[2], place, "reward");
        if (!outcome[3].is_boolean()) {
          check.Fail(
              internal::StrFormat("%s: done must be true or false, got %s",
                                  place.c_str(), Quote(outcome[3]).c_str()));
        }
        const bool terminated = outcome[3].get<bool>();
        if (p > 0.0) {
          can_happen = true;
          if (!terminated || r != 0.0) ends_episode[s] = 0;
        }
        outcomes_in_row_order.push_back({s, a, next_state, p, r, terminated});
      }
      if (!can_happen) ends_episode[s] = 0;
    }
  }

  // Gymnasium backs up r + gamma (1 - terminated) V(s2). A terminated outcome
  // into a state that ends the episode is that backup as it stands (V(s2) =
  // 0); one into any other state, whose own value is not 0, goes to the sink.
  const auto to_sink = [&](const Outcome& outcome) {
    return outcome.terminated && outcome.p > 0.0 && !ends_episode[outcome.s] &&
           !ends_episode[outcome.next_state];
  };
  const bool needs_sink = std::any_of(outcomes_in_row_order.begin(),
                                      outcomes_in_row_order.end(), to_sink);
  const int sink = num_states;
  MdpBuilder builder =
      NewBuilder(num_states + (needs_sink ? 1 : 0), num_actions, source);
  builder.SetContext(source);
  builder.SetRowSumTolerance(row_sum_tolerance);
  if (needs_sink) {
    builder.SetTerminal(sink);
    builder.SetNumShownStates(num_states);
  }
  for (int s = 0; s < num_states; ++s) {
    if (ends_episode[s]) builder.SetTerminal(s);
  }
  builder.Reserve(static_cast<int64_t>(outcomes_in_row_order.size()));
  for (size_t k = 0; k < outcomes_in_row_order.size();) {
    const Outcome& first = outcomes_in_row_order[k];
    if (!ends_episode[first.s]) {
      builder.AddTransition(first.s, first.a,
                            to_sink(first) ? sink : first.next_state, first.p,
                            first.r);
      ++k;
      continue;
    }
    // A state that ends the episode is terminal, with no rows of its own;
    // what it lists must still be a distribution.
    double sum = 0.0;
    for (; k < outcomes_in_row_order.size() &&
           outcomes_in_row_order[k].s == first.s &&
           outcomes_in_row_order[k].a == first.a;
         ++k) {
      sum += outcomes_in_row_order[k].p;
    }
    builder.CheckRowSum(first.s, first.a, sum);
  }
  return std::move(builder).Build();
}

Mdp ReadGymJson(const std::string& path, double row_sum_tolerance) {
  return ParseGymJson(ReadTextFile(path, "Gymnasium"), path, row_sum_tolerance);
}

std::string WriteMdpJson(const Mdp& mdp, std::optional<double> discount) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  // One transition a line, each number as nlohmann writes it: the shortest
  // text that reads back as the same double.
  std::string out =
      internal::StrFormat("{\n  \"states\": %d,\n  \"actions\": %d,\n", S, A);
  if (discount) out += "  \"discount\": " + Json(*discount).dump() + ",\n";
  out += "  \"transitions\": [";
  bool first = true;
  for (int a = 0; a < A; ++a) {
    for (int s = 0; s < S; ++s) {
      const int64_t row = mdp.row(s, a);
      for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
           ++k) {
        out += first ? "\n    " : ",\n    ";
        first = false;
        out += Json::array({s, a, mdp.next_states()[k], mdp.probabilities()[k],
                            mdp.rewards()[k]})
                   .dump();
      }
    }
  }
  Json terminal = Json::array();
  Json state_names = Json::array();
  Json action_names = Json::array();
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) terminal.push_back(s);
    state_names.push_back(mdp.state_name(s));
  }
  for (int a = 0; a < A; ++a) action_names.push_back(mdp.action_name(a));
  const std::span<const double> start = mdp.start_distribution();
  const auto dump = [](const Json& value) {
    return value.dump(-1, ' ', false, Json::error_handler_t::replace);
  };
  out += "\n  ]";
  if (mdp.has_unavailable_actions()) {
    Json available = Json::array();
    for (int s = 0; s < S; ++s) available.push_back(mdp.available_actions(s));
    out += ",\n  \"available_actions\": " + dump(available);
  }
  out += ",\n  \"terminal\": " + dump(terminal) + ",\n  \"start\": " +
         dump(Json(std::vector<double>(start.begin(), start.end()))) +
         ",\n  \"state_names\": " + dump(state_names) +
         ",\n  \"action_names\": " + dump(action_names) + "\n}\n";
  return out;
}

}  // namespace bellman
