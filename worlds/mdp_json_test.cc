#include "bellman/worlds/mdp_json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/tests/same_model.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using Json = nlohmann::json;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::string DataPath(const std::string& name) {
  const char* root = std::getenv("BELLMAN_SOURCE_DIR");
  // Run by hand rather than by CTest, the data are found from this file's path.
  const std::filesystem::path source_dir =
      root != nullptr
          ? std::filesystem::path(root)
          : std::filesystem::path(__FILE__).parent_path().parent_path();
  return (source_dir / "tests" / "data" / "json" / name).string();
}

std::string FileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The message of the InvalidInput that `read` throws.
std::string ErrorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const InvalidInput& error) {
    return error.what();
  }
  return "(no InvalidInput thrown)";
}

template <typename T>
std::vector<T> ToVector(std::span<const T> values) {
  return std::vector<T>(values.begin(), values.end());
}
std::vector<double> ToVector(const EntryRewards& values) {
  return std::vector<double>(values.begin(), values.end());
}

// (s, a, s2) -> (p, r) over the stored CSR entries.
using Entries = std::map<std::tuple<int, int, int>, std::pair<double, double>>;

Entries EntriesOf(const Mdp& mdp) {
  Entries entries;
  for (int a = 0; a < mdp.num_actions(); ++a) {
    for (int s = 0; s < mdp.num_states(); ++s) {
      const int64_t row = mdp.row(s, a);
      for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
           ++k) {
        entries[{s, a, mdp.next_states()[k]}] = {mdp.probabilities()[k],
                                                 mdp.rewards()[k]};
      }
    }
  }
  return entries;
}

void ExpectEntries(const Mdp& mdp, const Entries& expected) {
  const Entries actual = EntriesOf(mdp);
  EXPECT_EQ(actual.size(), expected.size());
  for (const auto& [key, value] : expected) {
    const auto [s, a, next_state] = key;
    SCOPED_TRACE(::testing::Message()
                 << "s=" << s << " a=" << a << " s2=" << next_state);
    const auto it = actual.find(key);
    ASSERT_NE(it, actual.end());
    EXPECT_NEAR(it->second.first, value.first, 1e-15);
    EXPECT_NEAR(it->second.second, value.second, 1e-15);
  }
}

// The worked example of mdp_json.h; it is the model drawn in mdp/mdp.h.
constexpr char kWorkedExample[] = R"({
  "states": 3,
  "actions": 2,
  "transitions": [
    [0, 0, 1, 0.5, 0.0],
    [0, 0, 2, 0.5, 1.0],
    [1, 0, 2, 1.0, 1.0],
    [0, 1, 0, 1.0, 0.0],
    [1, 1, 0, 1.0, 0.0]
  ],
  "terminal": [2],
  "start": [1.0, 0.0, 0.0],
  "state_names": ["far", "near", "goal"],
  "action_names": ["walk", "rest"]
})";

TEST(MdpJsonTest, WorkedExampleGivesTheArraysDrawnInMdpH) {
  const Mdp mdp = ParseMdpJson(kWorkedExample, "example.json");
  EXPECT_EQ(mdp.num_states(), 3);
  EXPECT_EQ(mdp.num_actions(), 2);
  EXPECT_THAT(ToVector(mdp.row_offsets()), ElementsAre(0, 2, 3, 3, 4, 5, 5));
  EXPECT_THAT(ToVector(mdp.next_states()), ElementsAre(1, 2, 2, 0, 0));
  EXPECT_THAT(ToVector(mdp.probabilities()), ElementsAre(0.5, 0.5, 1, 1, 1));
  EXPECT_THAT(ToVector(mdp.rewards()), ElementsAre(0, 1, 1, 0, 0));
  EXPECT_THAT(ToVector(mdp.expected_rewards()),
              ElementsAre(0.5, 1, 0, 0, 0, 0));
  EXPECT_THAT(ToVector(mdp.terminal_flags()), ElementsAre(0, 0, 1));
  EXPECT_THAT(ToVector(mdp.start_distribution()), ElementsAre(1, 0, 0));
  EXPECT_EQ(mdp.state_name(1), "near");
  EXPECT_EQ(mdp.action_name(1), "rest");
}

TEST(MdpJsonTest, MergesDuplicatesInAnyOrderAndDropsZeroProbabilities) {
  const Mdp mdp = ParseMdpJson(R"({
    "states": 3, "actions": 2, "terminal": [2, 2, 2],
    "transitions": [
      [1, 1, 0, 0.25, 2.0],
      [0, 0, 1, 0.25, 1.0],
      [0, 0, 0, 0.5, 0.0],
      [0, 0, 1, 0.25, 3.0],
      [1, 1, 2, 0.75, -1.0],
      [0, 1, 2, 1.0, 5.0],
      [1, 0, 1, 0.0, 9.0],
      [1.0, 0.0, 0.0, 1, 0]
    ]})",
                               "dup.json");
  // Merged by hand: (0,0,1) is 0.25 + 0.25 with reward (0.25*1 + 0.25*3) / 0.5
  // = 2; (1,0,1) has p = 0 and goes; state 2 is terminal with empty rows.
  ExpectEntries(mdp, {{{0, 0, 0}, {0.5, 0.0}},
                      {{0, 0, 1}, {0.5, 2.0}},
                      {{1, 0, 0}, {1.0, 0.0}},
                      {{0, 1, 2}, {1.0, 5.0}},
                      {{1, 1, 0}, {0.25, 2.0}},
                      {{1, 1, 2}, {0.75, -1.0}}});
  EXPECT_THAT(ToVector(mdp.terminal_flags()), ElementsAre(0, 0, 1));
  EXPECT_DOUBLE_EQ(mdp.expected_reward(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(mdp.expected_reward(1, 1), 0.25 * 2.0 - 0.75);
}

TEST(MdpJsonTest, DefaultsStartOnStateZeroWithNoTerminalsAndGenericNames) {
  const Mdp mdp = ParseMdpJson(
      R"({"states": 2.0, "actions": 1,
          "transitions": [[0, 0, 1, 1, 0], [1, 0, 1, 1, 0]]})",
      "defaults.json");
  EXPECT_THAT(ToVector(mdp.start_distribution()), ElementsAre(1, 0));
  EXPECT_EQ(mdp.num_terminal_states(), 0);
  EXPECT_EQ(mdp.state_name(1), "s1");
  EXPECT_EQ(mdp.action_name(0), "a0");
}

TEST(MdpJsonTest, RowSumToleranceIsTheCallersAndRowsAreRescaled) {
  const std::string text =
      R"({"states": 1, "actions": 1, "transitions": [[0, 0, 0, 0.999999, 0]]})";
  EXPECT_THAT(
      ErrorOf([&] { ParseMdpJson(text, "tol.json"); }),
      HasSubstr("tol.json: state 0, action 0: probabilities sum to 0.999999"));
  const Mdp mdp = ParseMdpJson(text, "tol.json", 1e-5);
  EXPECT_THAT(ToVector(mdp.probabilities()), ElementsAre(1.0));
}

TEST(MdpJsonTest, ReadsTheChainSampleFile) {
  const Mdp mdp = ReadMdpJson(DataPath("chain2.json"));
  // The numbers written in tests/data/json/chain2.json.
  ExpectEntries(mdp, {{{0, 0, 0}, {1.0, 0.0}},
                      {{0, 1, 1}, {0.9, 1.0}},
                      {{0, 1, 0}, {0.1, 0.0}}});
  EXPECT_THAT(ToVector(mdp.terminal_flags()), ElementsAre(0, 1));
  EXPECT_THAT(ToVector(mdp.start_distribution()), ElementsAre(1, 0));
  EXPECT_EQ(mdp.state_name(0), "start");
  EXPECT_EQ(mdp.state_name(1), "end");
  EXPECT_EQ(mdp.action_name(0), "stay");
  EXPECT_EQ(mdp.action_name(1), "go");
}

TEST(MdpJsonTest, SampleFileWithATypoNamesTheFileAndTheKey) {
  const std::string path = DataPath("typo_termnal.json");
  EXPECT_THAT(
      ErrorOf([&] { ReadMdpJson(path); }),
      AllOf(HasSubstr(path + ": "), HasSubstr("unknown key \"termnal\""),
            HasSubstr("terminal")));
}

TEST(MdpJsonTest, MissingFileAndDirectoryNameThePathAndTheReason) {
  const std::string missing = "/nonexistent/dir/lake.json";
  EXPECT_THAT(ErrorOf([&] { ReadMdpJson(missing); }),
              AllOf(HasSubstr(missing), HasSubstr(std::strerror(ENOENT))));
  EXPECT_THAT(ErrorOf([&] { ReadGymJson(missing); }),
              AllOf(HasSubstr(missing), HasSubstr(std::strerror(ENOENT))));
  const std::string directory = ::testing::TempDir();
  EXPECT_THAT(ErrorOf([&] { ReadMdpJson(directory); }),
              AllOf(HasSubstr(directory), HasSubstr(std::strerror(EISDIR))));
}

TEST(MdpJsonTest, TooManyRowsForTheBuilderNamesTheFile) {
  // Every state terminal, so no transitions are needed, yet 50000 x 50000 rows
  // are more than the model can index.
  std::string terminal;
  for (int s = 0; s < 50000; ++s) {
    if (s > 0) terminal += ',';
    terminal += std::to_string(s);
  }
  const std::string text =
      R"({"states": 50000, "actions": 50000, "transitions": [],
          "terminal": [)" +
      terminal + "]}";
  EXPECT_THAT(ErrorOf([&] { ParseMdpJson(text, "big.json"); }),
              AllOf(HasSubstr("big.json: "), HasSubstr("more rows")));
}

struct BadInput {
  std::string name;
  std::string text;
  std::vector<std::string> expected;  // substrings of the message
};

void PrintTo(const BadInput& input, std::ostream* os) { *os << input.name; }

class MdpJsonBadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(MdpJsonBadInputTest, ThrowsInvalidInputNamingFileAndPlace) {
  const std::string message =
      ErrorOf([&] { ParseMdpJson(GetParam().text, "lake.json"); });
  EXPECT_THAT(message, HasSubstr("lake.json"));
  for (const std::string& expected : GetParam().expected) {
    EXPECT_THAT(message, HasSubstr(expected));
  }
}

// A valid two-state chain for the cases to spoil: {"states": 2, "actions": 1,
// "transitions": [[0, 0, 1, 1, 0]], "terminal": [1]}.
std::string Chain(const std::string& transitions,
                  const std::string& extra = "") {
  return R"({"states": 2, "actions": 1, "terminal": [1], "transitions": )" +
         transitions + extra + "}";
}
const std::string kRow = "[[0, 0, 1, 1, 0]]";

INSTANTIATE_TEST_SUITE_P(
    AllKinds, MdpJsonBadInputTest,
    ::testing::Values(
        BadInput{"SyntaxError",
                 "{\"states\": 2,\n \"actions\" 1}",
                 {"lake.json:2:12: not valid JSON: ", "expected ':'"}},
        BadInput{"EmptyText", "", {"lake.json:1:1: not valid JSON"}},
        BadInput{"TrailingText",
                 Chain(kRow) + " x",
                 {"lake.json:1:80: not valid JSON"}},
        BadInput{"NumberOverflow",
                 "{\"states\": 2, \"actions\": 1, \"terminal\": [1],\n"
                 "\"transitions\": [[0, 0, 1, 1, 1e400]]}",
                 {"lake.json:2:30: not valid JSON: ", "1e400"}},
        BadInput{"NegativeOverflow",
                 Chain("[[0, 0, 1, 1, -1e400]]"),
                 {"lake.json:1:75: not valid JSON", "-1e400"}},
        BadInput{
            "TopLevelNotObject", "[1, 2]", {"top level must be an object"}},
        BadInput{"MissingStates",
                 R"({"actions": 1, "transitions": []})",
                 {"missing \"states\""}},
        BadInput{
            "StatesString",
            R"({"states": "abc", "actions": 1, "transitions": []})",
            {"lake.json: \"states\" must be a positive integer, got \"abc\""}},
        BadInput{"StatesZero",
                 R"({"states": 0, "actions": 1, "transitions": []})",
                 {"\"states\" must be a positive integer, got 0"}},
        BadInput{"StatesNegative",
                 R"({"states": -3, "actions": 1, "transitions": []})",
                 {"\"states\" must be a positive integer, got -3"}},
        BadInput{"StatesFractional",
                 R"({"states": 1.5, "actions": 1, "transitions": []})",
                 {"\"states\" must be a positive integer, got 1.5"}},
        BadInput{"StatesTooMany",
                 R"({"states": 3000000000, "actions": 1, "transitions": []})",
                 {"\"states\" is 3000000000, more than the 2147483647"}},
        BadInput{"MissingActions",
                 R"({"states": 1, "transitions": []})",
                 {"missing \"actions\""}},
        BadInput{"ActionsNull",
                 R"({"states": 1, "actions": null, "transitions": []})",
                 {"\"actions\" must be a positive integer, got null"}},
        BadInput{"MissingTransitions",
                 R"({"states": 1, "actions": 1})",
                 {"missing \"transitions\""}},
        BadInput{"TransitionsNotArray",
                 Chain("{}"),
                 {"\"transitions\" must be an array"}},
        BadInput{
            "TransitionTooShort",
            Chain("[[0, 0, 1, 1, 0], [0, 0, 1]]"),
            {"transitions[1] must be an array of 5 numbers", "got [0,0,1]"}},
        BadInput{"TransitionNotArray",
                 Chain("[5]"),
                 {"transitions[0] must be an array of 5 numbers"}},
        BadInput{"StateFractional",
                 Chain("[[0.5, 0, 1, 1, 0]]"),
                 {"transitions[0]: state must be an integer, got 0.5"}},
        BadInput{"StateString",
                 Chain(R"([["0", 0, 1, 1, 0]])"),
                 {"transitions[0]: state must be an integer, got \"0\""}},
        BadInput{"StateOutOfRange",
                 Chain("[[0, 0, 1, 1, 0], [2, 0, 1, 1, 0]]"),
                 {"transitions[1]: state 2 out of range [0, 2)"}},
        BadInput{"ActionOutOfRange",
                 Chain("[[0, 1, 1, 1, 0]]"),
                 {"transitions[0]: action 1 out of range [0, 1)"}},
        BadInput{"NextStateNegative",
                 Chain("[[0, 0, -1, 1, 0]]"),
                 {"transitions[0]: next state -1 out of range [0, 2)"}},
        BadInput{"ProbabilityNegative",
                 Chain("[[0, 0, 1, -0.5, 0]]"),
                 {"transitions[0]: probability must be a number in [0, 1], got "
                  "-0.5"}},
        BadInput{"ProbabilityAboveOne",
                 Chain("[[0, 0, 1, 1.5, 0]]"),
                 {"transitions[0]: probability must be a number in [0, 1], got "
                  "1.5"}},
        BadInput{"ProbabilityString",
                 Chain(R"([[0, 0, 1, "1", 0]])"),
                 {"transitions[0]: probability must be a number in [0, 1], got "
                  "\"1\""}},
        BadInput{"RewardNull",
                 Chain("[[0, 0, 1, 1, null]]"),
                 {"transitions[0]: reward must be a number, got null"}},
        BadInput{"TerminalMovesAway",
                 Chain("[[0, 0, 1, 1, 0], [1, 0, 0, 1, 0]]"),
                 {"transitions[1]: state 1 is terminal; a terminal state is "
                  "absorbing and may list only its self-loop with reward 0, "
                  "not a move to state 0"}},
        BadInput{"TerminalLoopPays",
                 Chain("[[0, 0, 1, 1, 0], [1, 0, 1, 1, 2.5]]"),
                 {"transitions[1]: state 1 is terminal", "not reward 2.5"}},
        BadInput{"TerminalLoopNotWhole",
                 Chain("[[0, 0, 1, 1, 0], [1, 0, 1, 0.5, 0]]"),
                 {"lake.json: state 1, action 0: probabilities sum to 0.5, "
                  "not 1"}},
        BadInput{
            "TerminalNotArray",
            R"({"states": 2, "actions": 1, "terminal": 1, "transitions": []})",
            {"\"terminal\" must be an array of state indices, got 1"}},
        BadInput{"TerminalOutOfRange",
                 R"({"states": 2, "actions": 1, "terminal": [1, 5],
                "transitions": []})",
                 {"terminal[1]: state 5 out of range [0, 2)"}},
        BadInput{"TerminalFractional",
                 R"({"states": 2, "actions": 1, "terminal": [0.5],
                "transitions": []})",
                 {"terminal[0]: state must be an integer, got 0.5"}},
        BadInput{"StartTooShort",
                 Chain(kRow, R"(, "start": [1])"),
                 {"\"start\" must be an array of probabilities, one per state "
                  "(2), got [1]"}},
        BadInput{"StartNegative",
                 Chain(kRow, R"(, "start": [1.5, -0.5])"),
                 {"start[0]: probability must be a number in [0, 1], got 1.5"}},
        BadInput{"StartSum",
                 Chain(kRow, R"(, "start": [0.25, 0.25])"),
                 {"lake.json: start distribution sums to 0.5"}},
        BadInput{
            "RowSum",
            Chain("[[0, 0, 1, 0.5, 0], [0, 0, 0, 0.4, 0]]"),
            {"lake.json: state 0, action 0: probabilities sum to 0.9, not 1"}},
        BadInput{"MissingRow",
                 R"({"states": 3, "actions": 1, "terminal": [2],
                     "transitions": [[0, 0, 2, 1, 0]]})",
                 {"lake.json: state 1, action 0: no outcomes"}},
        BadInput{
            "UnknownKey",
            R"({"states": 2, "actions": 1, "termnal": [1], "transitions": []})",
            {"lake.json: unknown key \"termnal\"",
             "states, actions, transitions, terminal, start, state_names, "
             "action_names"}},
        BadInput{
            "DuplicateKey",
            R"({"states": 2, "actions": 1, "states": 3, "transitions": []})",
            {"lake.json: duplicate key \"states\""}},
        BadInput{
            "StateNamesTooFew",
            Chain(kRow, R"(, "state_names": ["a"])"),
            {"\"state_names\" must be an array of strings, one per state (2)"}},
        BadInput{"StateNameNotString",
                 Chain(kRow, R"(, "state_names": ["a", 2])"),
                 {"state_names[1] must be a string, got 2"}},
        BadInput{"ActionNamesNotArray",
                 Chain(kRow, R"(, "action_names": "go")"),
                 {"\"action_names\" must be an array of strings, one per "
                  "action (1), got \"go\""}},
        BadInput{"AvailableActionsNotAnArray",
                 Chain(kRow, R"(, "available_actions": [0, []])"),
                 {"lake.json: available_actions[0] must be an array of "
                  "actions (indices or names), got 0"}},
        BadInput{"AvailableActionsOnePerState",
                 Chain(kRow, R"(, "available_actions": [[0]])"),
                 {"lake.json: \"available_actions\" must be an array of "
                  "action lists, one per state (2), got [[0]]"}},
        BadInput{"AvailableActionOutOfRange",
                 Chain(kRow, R"(, "available_actions": [[1], []])"),
                 {"lake.json: available_actions[0][0]: action 1 out of range "
                  "[0, 1)"}},
        BadInput{"AvailableActionUnknownName",
                 Chain(kRow, R"(, "available_actions": [["go"], []])"),
                 {"lake.json: available_actions[0][0]: \"go\" is not an "
                  "action name (the file has no \"action_names\")"}},
        BadInput{"AvailableActionTwice",
                 Chain(kRow, R"(, "available_actions": [[0, 0], []])"),
                 {"lake.json: available_actions[0][1]: action 0 is listed "
                  "twice"}},
        BadInput{"NoAvailableAction",
                 Chain("[]", R"(, "available_actions": [[], []])"),
                 {"lake.json: state 0 has no available action (a state that "
                  "takes no action must be terminal)"}},
        BadInput{"TransitionOfAnUnavailableAction",
                 R"({"states": 2, "actions": 2, "terminal": [1],
                     "transitions": [[0, 0, 1, 1, 0], [0, 1, 1, 1, 0]],
                     "available_actions": [[0], []]})",
                 {"lake.json: transitions[1]: action 1 is not available in "
                  "state 0 (available_actions[0]), so it can have no "
                  "transitions"}},
        BadInput{"MoreRowsThanTransitions",
                 R"({"states": 2000000000, "actions": 1, "transitions": []})",
                 {"2000000000 states x 1 actions need at least 2000000000 "
                  "transitions"}}),
    [](const ::testing::TestParamInfo<BadInput>& info) {
      return info.param.name;
    });

// The worked example of mdp_json.h's "available_actions": "near" keeps
// "walk" alone; the goal's empty list is ignored, as it is terminal.
TEST(MdpJsonTest, AvailableActionsByNameOrIndexAndWrittenBack) {
  const std::string text = R"({
    "states": 3, "actions": 2,
    "transitions": [[0, 0, 1, 0.5, 0.0], [0, 0, 2, 0.5, 1.0],
                    [1, 0, 2, 1.0, 1.0], [0, 1, 0, 1.0, 0.0]],
    "terminal": [2],
    "state_names": ["far", "near", "goal"],
    "action_names": ["walk", "rest"],
    "available_actions": [["rest", 0], ["walk"], []]
  })";
  const Mdp mdp = ParseMdpJson(text, "walk.json");
  ASSERT_TRUE(mdp.has_unavailable_actions());
  EXPECT_TRUE(mdp.is_available(0, 0));
  EXPECT_TRUE(mdp.is_available(0, 1));
  EXPECT_TRUE(mdp.is_available(1, 0));
  EXPECT_FALSE(mdp.is_available(1, 1));
  EXPECT_TRUE(mdp.is_available(2, 1));
  const std::string written = WriteMdpJson(mdp);
  EXPECT_THAT(written, HasSubstr("\"available_actions\": [[0,1],[0],[0,1]]"));
  testing::ExpectSameModel(mdp, ParseMdpJson(written, "back.json"));
  // Without the key, every action of "near" needs its transitions again.
  Json every_action = Json::parse(written);
  every_action.erase("available_actions");
  EXPECT_THAT(ErrorOf([&] { ParseMdpJson(every_action.dump(), "x"); }),
              HasSubstr("state near, action rest: no outcomes"));
}

// What tools without a terminal flag write: the absorbing self-loop, paying 0,
// for every action or only some, split or whole. It is the model of the same
// file without those lines.
TEST(MdpJsonTest, TerminalSelfLoopsWithRewardZeroAreAccepted) {
  const Mdp expected = ParseMdpJson(R"({"states": 2, "actions": 2,
      "transitions": [[0, 0, 1, 1, 3], [0, 1, 0, 1, 0]], "terminal": [1]})",
                                    "lake.json");
  for (const std::string loops :
       {"[1, 0, 1, 1, 0], [1, 1, 1, 1.0, -0.0]", "[1, 1, 1, 1, 0]",
        "[1, 0, 1, 0.25, 0], [1, 0, 1, 0.75, 0], [1, 1, 1, 0, 0], "
        "[1, 1, 1, 1, 0]"}) {
    SCOPED_TRACE(loops);
    const Mdp mdp = ParseMdpJson(R"({"states": 2, "actions": 2,
        "transitions": [)" + loops + R"(, [0, 0, 1, 1, 3], [0, 1, 0, 1, 0]],
        "terminal": [1]})",
                                 "lake.json");
    EXPECT_EQ(EntriesOf(mdp), EntriesOf(expected));
    EXPECT_THAT(ToVector(mdp.terminal_flags()), ElementsAre(0, 1));
    EXPECT_EQ(mdp.num_shown_states(), 2);
  }
}

TEST(MdpJsonTest, RepeatedTerminalEntriesAreFine) {
  const Mdp mdp = ParseMdpJson(
      R"({"states": 2, "actions": 1, "terminal": [1, 1.0, 1],
          "transitions": [[0, 0, 1, 1, 0]]})",
      "lake.json");
  EXPECT_THAT(ToVector(mdp.terminal_flags()), ElementsAre(0, 1));
}

// Gymnasium tables.

// How a Gymnasium-style FrozenLake table is written, from first principles: the
// intended direction with `success_probability`, each perpendicular one (a - 1
// and a + 1 mod 4) with the rest split in two, a wall bump staying put and
// listed as its own entry, reward on arrival by the kind of cell entered, done
// on entering a terminal cell (G, and H when holes are terminal), terminal
// cells listing a self-loop with done = true as Gymnasium does.
struct GymLakeRules {
  double success_probability = 0.5;
  double hole_reward = -1.0;
  bool holes_terminal = false;
};

Json GymLakeTable(const std::vector<std::string>& rows,
                  const GymLakeRules& rules) {
  const int num_rows = static_cast<int>(rows.size());
  const int num_cols = static_cast<int>(rows[0].size());
  const auto is_terminal = [&](char c) {
    return c == 'G' || (c == 'H' && rules.holes_terminal);
  };
  const auto reward = [&](char c) {
    return c == 'G' ? 1.0 : c == 'H' ? rules.hole_reward : 0.0;
  };
  const double slip = (1.0 - rules.success_probability) / 2.0;
  Json table = Json::object();
  for (int row = 0; row < num_rows; ++row) {
    for (int col = 0; col < num_cols; ++col) {
      const int s = row * num_cols + col;
      Json actions = Json::object();
      // 0 left, 1 down, 2 right, 3 up.
      for (int a = 0; a < 4; ++a) {
        Json outcomes = Json::array();
        if (is_terminal(rows[row][col])) {
          outcomes.push_back(Json::array({1.0, s, 0.0, true}));
        } else {
          const std::pair<int, double> moves[] = {
              {(a + 3) % 4, slip},
              {a, rules.success_probability},
              {(a + 1) % 4, slip}};
          for (const auto& [direction, p] : moves) {
            int r2 = row;
            int c2 = col;
            if (direction == 0) c2 = std::max(col - 1, 0);
            if (direction == 1) r2 = std::min(row + 1, num_rows - 1);
            if (direction == 2) c2 = std::min(col + 1, num_cols - 1);
            if (direction == 3) r2 = std::max(row - 1, 0);
            const char entered = rows[r2][c2];
            outcomes.push_back(
                Json::array({p, r2 * num_cols + c2, reward(entered),
                             is_terminal(entered)}));
          }
        }
        actions[std::to_string(a)] = std::move(outcomes);
      }
      table[std::to_string(s)] = std::move(actions);
    }
  }
  return table;
}

// Every (s, a, s2) probability and reward, r(s,a), terminal flags and rho.
void ExpectSameModel(const Mdp& actual, const Mdp& expected) {
  ASSERT_EQ(actual.num_states(), expected.num_states());
  ASSERT_EQ(actual.num_actions(), expected.num_actions());
  const Entries actual_entries = EntriesOf(actual);
  const Entries expected_entries = EntriesOf(expected);
  EXPECT_EQ(actual_entries.size(), expected_entries.size());
  for (const auto& [key, value] : expected_entries) {
    const auto [s, a, next_state] = key;
    SCOPED_TRACE(::testing::Message()
                 << "s=" << s << " a=" << a << " s2=" << next_state);
    const auto it = actual_entries.find(key);
    ASSERT_NE(it, actual_entries.end());
    EXPECT_NEAR(it->second.first, value.first, 1e-12);
    EXPECT_NEAR(it->second.second, value.second, 1e-12);
  }
  for (int s = 0; s < expected.num_states(); ++s) {
    EXPECT_EQ(actual.is_terminal(s), expected.is_terminal(s)) << "s=" << s;
    EXPECT_DOUBLE_EQ(actual.start_distribution()[s],
                     expected.start_distribution()[s])
        << "s=" << s;
    for (int a = 0; a < expected.num_actions(); ++a) {
      EXPECT_NEAR(actual.expected_reward(s, a), expected.expected_reward(s, a),
                  1e-12)
          << "s=" << s << " a=" << a;
    }
  }
}

const std::vector<std::string> k4x4 = {"SFFF", "FHFH", "FFFH", "HFFG"};
const std::vector<std::string> k8x8 = {"SFFFFFFF", "FFFFFFFF", "FFFHFFFF",
                                       "FFFFFHFF", "FFFHFFFF", "FHHFFFHF",
                                       "FHFFHFHF", "FFFHFFFG"};

struct GymLakeCase {
  std::string name;
  std::vector<std::string> rows;
  GymLakeRules rules;
  FrozenLakeDynamics dynamics;
};

void PrintTo(const GymLakeCase& c, std::ostream* os) { *os << c.name; }

class GymLakeTest : public ::testing::TestWithParam<GymLakeCase> {};

TEST_P(GymLakeTest, ImportedTableIsTheFrozenLakeModel) {
  const GymLakeCase& c = GetParam();
  const Mdp imported =
      ParseGymJson(GymLakeTable(c.rows, c.rules).dump(), "lake.json");
  ExpectSameModel(imported,
                  BuildFrozenLake(LakeMap::FromRows(c.rows), c.dynamics));
}

INSTANTIATE_TEST_SUITE_P(
    Maps, GymLakeTest,
    ::testing::Values(GymLakeCase{"Course4x4", k4x4, {}, {}},
                      GymLakeCase{"Course8x8", k8x8, {}, {}},
                      GymLakeCase{"HolesTerminal4x4",
                                  k4x4,
                                  {.holes_terminal = true},
                                  {.holes_terminal = true}},
                      GymLakeCase{"HolesTerminal8x8",
                                  k8x8,
                                  {.holes_terminal = true},
                                  {.holes_terminal = true}},
                      // Gymnasium's own slippery lake: thirds, holes terminal
                      // and paying nothing.
                      GymLakeCase{"Gymnasium4x4",
                                  k4x4,
                                  {.success_probability = 1.0 / 3.0,
                                   .hole_reward = 0.0,
                                   .holes_terminal = true},
                                  {.success_probability = 1.0 / 3.0,
                                   .reward_hole = 0.0,
                                   .holes_terminal = true}}),
    [](const ::testing::TestParamInfo<GymLakeCase>& info) {
      return info.param.name;
    });

TEST(GymJsonTest, SampleFileIsTheCourseTableOf4x4) {
  const std::string path = DataPath("frozenlake4x4_gym.json");
  EXPECT_EQ(Json::parse(FileText(path)), GymLakeTable(k4x4, {}));
  ExpectSameModel(ReadGymJson(path), BuildFrozenLake(LakeMap::FromRows(k4x4)));
}

TEST(GymJsonTest, KeysInAnyOrderDuplicatesSummedAndZeroRewardEndsTerminal) {
  // Every outcome of state 2 is done with reward 0 (Gymnasium's H and G): it
  // ends the episode, so it is terminal, reached done from state 0 and not
  // done from state 1 alike, and no sink is needed.
  const Mdp mdp = ParseGymJson(R"({
    "2": {"1": [[1.0, 2, 0.0, true]], "0": [[1.0, 0, 0.0, true]]},
    "0": {"1": [[0.25, 0, 0.0, false], [0.25, 0, 2.0, false],
                [0.5, 1, 0.0, false]],
          "0": [[0.5, 2, 1.0, true], [0.5, 1, 0.0, false]]},
    "1": {"0": [[1.0, 2, 3.0, false]], "1": [[1.0, 1, -1.0, false]]}})",
                               "gym.json");
  ExpectEntries(mdp, {{{0, 0, 1}, {0.5, 0.0}},
                      {{0, 0, 2}, {0.5, 1.0}},
                      {{0, 1, 0}, {0.5, 1.0}},
                      {{0, 1, 1}, {0.5, 0.0}},
                      {{1, 0, 2}, {1.0, 3.0}},
                      {{1, 1, 1}, {1.0, -1.0}}});
  EXPECT_THAT(ToVector(mdp.terminal_flags()), ElementsAre(0, 0, 1));
  EXPECT_EQ(mdp.num_shown_states(), 3);
  EXPECT_THAT(ToVector(mdp.start_distribution()), ElementsAre(1, 0, 0));
}

// State 1 is reached with done = true from state 0 and with done = false from
// state 2, and has rows of its own: it stays an ordinary state, and the done
// outcomes (both of state 0's, merged, and state 1's own) go to the sink,
// state 3, which is terminal and not shown.
TEST(GymJsonTest, DoneIntoAStateWithRowsOfItsOwnGoesToTheSink) {
  const Mdp mdp = ParseGymJson(R"({
    "0": {"0": [[0.5, 1, 2.0, true], [0.25, 2, 4.0, true],
                [0.25, 0, 0.0, false]]},
    "1": {"0": [[1.0, 1, -1.0, true]]},
    "2": {"0": [[1.0, 1, 0.0, false]]}})",
                               "gym.json");
  EXPECT_EQ(mdp.num_states(), 4);
  EXPECT_EQ(mdp.num_shown_states(), 3);
  EXPECT_THAT(ToVector(mdp.terminal_flags()), ElementsAre(0, 0, 0, 1));
  EXPECT_THAT(ToVector(mdp.start_distribution()), ElementsAre(1, 0, 0, 0));
  ExpectEntries(mdp, {{{0, 0, 0}, {0.25, 0.0}},
                      {{0, 0, 3}, {0.75, (0.5 * 2.0 + 0.25 * 4.0) / 0.75}},
                      {{1, 0, 3}, {1.0, -1.0}},
                      {{2, 0, 1}, {1.0, 0.0}}});
}

// An outcome that cannot happen changes nothing: state 1 is reached done only
// with p = 0, so it is neither terminal nor a reason for a sink, and state 2's
// p = 0 outcome that is not done does not keep it from ending the episode.
TEST(GymJsonTest, OutcomesWithProbabilityZeroHaveNoEffect) {
  const Mdp mdp = ParseGymJson(R"({
    "0": {"0": [[1.0, 1, 0.0, false], [0.0, 1, 7.0, true]],
          "1": [[1.0, 2, 1.0, true]]},
    "1": {"0": [[1.0, 0, 1.0, false]], "1": [[1.0, 1, 0.0, false]]},
    "2": {"0": [[1.0, 2, 0.0, true], [0.0, 0, 5.0, false]],
          "1": [[1.0, 2, 0.0, true]]}})",
                               "gym.json");
  EXPECT_EQ(mdp.num_states(), 3);
  EXPECT_EQ(mdp.num_shown_states(), 3);
  EXPECT_THAT(ToVector(mdp.terminal_flags()), ElementsAre(0, 0, 1));
  ExpectEntries(mdp, {{{0, 0, 1}, {1.0, 0.0}},
                      {{0, 1, 2}, {1.0, 1.0}},
                      {{1, 0, 0}, {1.0, 1.0}},
                      {{1, 1, 1}, {1.0, 0.0}}});
}

class GymJsonBadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(GymJsonBadInputTest, ThrowsInvalidInputNamingFileAndPlace) {
  const std::string message =
      ErrorOf([&] { ParseGymJson(GetParam().text, "gym.json"); });
  EXPECT_THAT(message, HasSubstr("gym.json"));
  for (const std::string& expected : GetParam().expected) {
    EXPECT_THAT(message, HasSubstr(expected));
  }
}

// A valid two-state table, state 1 terminal, for the cases to spoil: P[0][0] is
// `state0_outcomes`, P[1] is `state1`.
std::string Table(
    const std::string& state0_outcomes,
    const std::string& state1 = R"({"0": [[1.0, 1, 0.0, true]]})") {
  return R"({"0": {"0": )" + state0_outcomes + R"(}, "1": )" + state1 + "}";
}

INSTANTIATE_TEST_SUITE_P(
    AllKinds, GymJsonBadInputTest,
    ::testing::Values(
        BadInput{"SyntaxError",
                 "{\"0\": {\"0\": [[1.0, 0, 0.0, false]]}\n,}",
                 {"gym.json:2:2: not valid JSON"}},
        BadInput{"NumberOverflow",
                 Table("[[1.0, 1, 1e999, true]]"),
                 {"gym.json:1:23: not valid JSON", "1e999"}},
        BadInput{
            "TopLevelArray", "[]", {"top level must be an object of states"}},
        BadInput{"Empty", "{}", {"top level must be an object of states"}},
        BadInput{"StateKeyNotIndex",
                 R"({"a": {}})",
                 {"gym.json: P: state key \"a\" is not an index"}},
        BadInput{"StateKeyLeadingZero",
                 R"({"0": {}, "01": {}})",
                 {"P: state key \"01\" is not an index"}},
        BadInput{"StateKeyGap",
                 R"({"0": {}, "2": {}})",
                 {"P: state key \"2\" out of range: expected \"0\" .. \"1\" "
                  "(one key per state)"}},
        BadInput{"DuplicateStateKey",
                 R"({"0": {}, "0": {}})",
                 {"gym.json: P: duplicate key \"0\""}},
        BadInput{"ActionsNotObject",
                 Table("[[1.0, 1, 0.0, true]]", "[]"),
                 {"P[1] must be an object of actions like P[0]", "got []"}},
        BadInput{"FirstStateNoActions",
                 R"({"0": {}, "1": {}})",
                 {"P[0] must be an object of actions"}},
        BadInput{
            "DifferentActionCount",
            Table(
                "[[1.0, 1, 0.0, true]]",
                R"({"0": [[1.0, 1, 0.0, true]], "1": [[1.0, 1, 0.0, true]]})"),
            {"P[1] must be an object of actions like P[0]", "P[0] has 1"}},
        BadInput{
            "ActionKeyNotIndex",
            Table("[[1.0, 1, 0.0, true]]", R"({"x": [[1.0, 1, 0.0, true]]})"),
            {"P[1]: action key \"x\" is not an index"}},
        BadInput{
            "ActionKeyOutOfRange",
            Table("[[1.0, 1, 0.0, true]]", R"({"1": [[1.0, 1, 0.0, true]]})"),
            {"P[1]: action key \"1\" out of range: expected \"0\" .. \"0\""}},
        BadInput{"DuplicateActionKey",
                 Table("[[1.0, 1, 0.0, true]]",
                       R"({"0": [[1.0, 1, 0.0, true]], "0": []})"),
                 {"gym.json: P[1]: duplicate key \"0\""}},
        BadInput{"OutcomesNotArray",
                 Table("{}"),
                 {"P[0][0] must be an array of outcomes [p, s2, r, done]"}},
        BadInput{"OutcomeTooShort",
                 Table("[[1.0, 1, 0.0, true], [1.0, 1]]"),
                 {"P[0][0][1] must be an array [p, s2, r, done], got [1.0,1]"}},
        BadInput{
            "ProbabilityAboveOne",
            Table("[[1.5, 1, 0.0, true]]"),
            {"P[0][0][0]: probability must be a number in [0, 1], got 1.5"}},
        BadInput{"NextStateFractional",
                 Table("[[1.0, 0.5, 0.0, true]]"),
                 {"P[0][0][0]: next state must be an integer, got 0.5"}},
        BadInput{"NextStateOutOfRange",
                 Table("[[1.0, 2, 0.0, true]]"),
                 {"P[0][0][0]: next state 2 out of range [0, 2)"}},
        BadInput{"RewardString",
                 Table(R"([[1.0, 1, "x", true]])"),
                 {"P[0][0][0]: reward must be a number, got \"x\""}},
        BadInput{"DoneNotBoolean",
                 Table("[[1.0, 1, 0.0, 1]]"),
                 {"P[0][0][0]: done must be true or false, got 1"}},
        BadInput{
            "RowSum",
            Table("[[0.5, 1, 0.0, true]]"),
            {"gym.json: state 0, action 0: probabilities sum to 0.5, not 1"}},
        BadInput{"NoOutcomes",
                 Table("[]"),
                 {"gym.json: state 0, action 0: no outcomes"}},
        // State 1 ends the episode (done, reward 0) but its row is not whole.
        BadInput{
            "RowSumOfAStateThatEndsTheEpisode",
            Table("[[1.0, 1, 0.0, true]]", R"({"0": [[0.5, 1, 0.0, true]]})"),
            {"gym.json: state 1, action 0: probabilities sum to 0.5, not 1"}}),
    [](const ::testing::TestParamInfo<BadInput>& info) {
      return info.param.name;
    });

// "discount": read back as written, absent when not given, refused outside
// [0, 1] and when not a number (a model's gamma, as a Cassandra file's).
TEST(MdpJsonTest, DiscountRoundTripsAndIsChecked) {
  const Mdp lake = BuildFrozenLake(FrozenLake4x4Map());
  for (const double discount : {0.0, 0.95, 1.0 - 1e-12, 1.0}) {
    const std::string text = WriteMdpJson(lake, discount);
    const ModelFile file = ParseMdpJsonFile(text, "d.json");
    ASSERT_TRUE(file.discount.has_value());
    EXPECT_EQ(*file.discount, discount);
    // The model itself is the one written without a discount.
    EXPECT_EQ(WriteMdpJson(file.mdp), WriteMdpJson(lake));
  }
  EXPECT_FALSE(
      ParseMdpJsonFile(WriteMdpJson(lake), "d.json").discount.has_value());
  const std::string base =
      R"({"states": 2, "actions": 1, "transitions": [[0, 0, 1, 1.0, 1.0]],
          "terminal": [1], "discount": )";
  for (const auto& [given, shown] :
       std::vector<std::pair<std::string, std::string>>{{"1.5", "1.5"},
                                                        {"-0.1", "-0.1"},
                                                        {"\"0.9\"", "\"0.9\""},
                                                        {"true", "true"},
                                                        {"null", "null"}}) {
    const std::string value = given;
    EXPECT_EQ(ErrorOf([&] { ParseMdpJsonFile(base + value + "}", "d.json"); }),
              "d.json: \"discount\" must be a number in [0, 1], got " + shown)
        << value;
  }
}

// 10^5 levels of nesting (a recursive dump overflowed the stack there):
// parsing, quoting in the message and destroying the tree do not recurse.
TEST(MdpJsonTest, DeeplyNestedValuesAreQuotedShort) {
  constexpr size_t kDepth = 100000;
  const std::string arrays =
      std::string(kDepth, '[') + std::string(kDepth, ']');
  const std::string cut = std::string(37, '[') + "...";
  EXPECT_EQ(ErrorOf([&] { ParseMdpJson(arrays, "d.json"); }),
            "d.json: the top level must be an object {\"states\": ..., "
            "\"actions\": ..., \"transitions\": [...]}, got " +
                cut);
  EXPECT_EQ(ErrorOf([&] { ParseGymJson(arrays, "d.json"); }),
            "d.json: the top level must be an object of states {\"0\": "
            "{\"0\": [[p, s2, r, done], ...], ...}, ...} (Gymnasium's "
            "env.unwrapped.P), got " +
                cut);
  std::string objects;
  for (size_t k = 0; k < kDepth; ++k) objects += "{\"a\":";
  objects += '1';
  objects.append(kDepth, '}');
  EXPECT_EQ(
      ErrorOf([&] { ParseMdpJson("{\"states\": " + objects + "}", "d.json"); }),
      "d.json: \"states\" must be a positive integer, got "
      "{\"a\":{\"a\":{\"a\":{\"a\":{\"a\":{\"a\":{\"a\":{\"...");
}

TEST(MdpJsonTest, KeyGivenTwiceDeepDownIsNamedByAShortPath) {
  const std::string deep = std::string(100000, '[') + R"({"a": 1, "a": 2})" +
                           std::string(100000, ']');
  std::string path;
  for (int level = 0; level < 14; ++level) path += "[0]";
  EXPECT_EQ(ErrorOf([&] { ParseMdpJson(deep, "d.json"); }),
            "d.json: " + path + "...: duplicate key \"a\"");
}

TEST(MdpJsonTest, RefusesRepeatedAndUnprintableNames) {
  const std::string model =
      R"({"states": 2, "actions": 2, "transitions": [[0, 0, 1, 1, 1],
          [0, 1, 1, 1, 0]], "terminal": [1], )";
  EXPECT_EQ(ErrorOf([&] {
              ParseMdpJson(model + R"("action_names": ["go", "go"]})",
                           "n.json");
            }),
            "n.json: \"action_names\": \"go\" given twice (entries 0 and 1)");
  EXPECT_EQ(ErrorOf([&] {
              ParseMdpJson(model + R"("state_names": ["a", "a"]})", "n.json");
            }),
            "n.json: \"state_names\": \"a\" given twice (entries 0 and 1)");
  EXPECT_EQ(ErrorOf([&] {
              ParseMdpJson(model + R"("state_names": ["a", ""]})", "n.json");
            }),
            "n.json: state_names[1] must be a name, not empty and without "
            "control codes, got \"\"");
  EXPECT_EQ(
      ErrorOf([&] {
        ParseMdpJson(model + R"("action_names": ["go", "a\u0001"]})", "n.json");
      }),
      "n.json: action_names[1] must be a name, not empty and without control "
      "codes, got \"a\\u0001\"");
  EXPECT_EQ(
      ErrorOf([&] {
        ParseMdpJson(model + R"("action_names": ["go", "a\tb"]})", "n.json");
      }),
      "n.json: action_names[1] must be a name, not empty and without control "
      "codes, got \"a\\tb\"");
}

TEST(MdpJsonTest, NoOutcomesNamesTheStateAndAction) {
  EXPECT_EQ(
      ErrorOf([&] {
        ParseMdpJson(R"({"states": 2, "actions": 2, "transitions":
            [[0, 0, 1, 1, 1]], "terminal": [1],
            "state_names": ["far", "goal"], "action_names": ["walk", "rest"]})",
                     "n.json");
      }),
      "n.json: state far, action rest: no outcomes (every non-terminal state "
      "needs a distribution over next states for every action)");
}

}  // namespace
}  // namespace bellman
