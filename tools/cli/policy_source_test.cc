#include "bellman/tools/cli/policy_source.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "bellman/mdp/base/error.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

const std::vector<std::string> kNames = {"left", "down", "right", "up"};

DeterministicPolicy ParsePolicy(const std::string& text,
                                const std::string& source, int num_states,
                                int num_actions) {
  EXPECT_EQ(num_actions, 4);
  const ParsedPolicy parsed = ParsePolicyText(text, source, num_states, kNames);
  EXPECT_TRUE(parsed.deterministic());
  return parsed.actions;
}

std::string ParseError(const std::string& text) {
  try {
    ParsePolicyText(text, "p.json", 2, kNames);
  } catch (const InvalidInput& error) {
    return error.what();
  }
  return "(accepted)";
}

TEST(ParsePolicyTest, ReadsEachFormat) {
  const DeterministicPolicy expected = {3, 1};
  EXPECT_EQ(ParsePolicy("[3, 1]", "p.json", 2, 4), expected);
  EXPECT_EQ(
      ParsePolicy("{\"policy\": [3, 1], \"world\": \"x\"}", "p.json", 2, 4),
      expected);
  EXPECT_EQ(ParsePolicy(" 3\n1 ", "p.txt", 2, 4), expected);
  // As Windows editors save them: a byte order mark, CRLF.
  EXPECT_EQ(ParsePolicy("\xEF\xBB\xBF[3,\r\n1]\r\n", "p.json", 2, 4), expected);
  EXPECT_EQ(ParsePolicy("\xEF\xBB\xBF"
                        "3\r\n1\r\n",
                        "p.txt", 2, 4),
            expected);
}

// Found by fuzz/policy_fuzzer.cc: a number that overflows a double is an
// out_of_range exception in nlohmann's parser, not a parse_error, and escaped
// as an uncaught exception. The fuzzer's input is kept as a seed in
// fuzz/corpus/policy/regression_number_overflow.json.
TEST(ParsePolicyTest, RefusesANumberTooLargeForADouble) {
  EXPECT_EQ(ParseError("[1e400, 0]"),
            "p.json:1:2: not valid JSON: number overflow parsing '1e400'");
  EXPECT_THAT(ParseError("{\"world\":1e400, \"policy\": [0, 0]}"),
              HasSubstr("number overflow"));
}

// Two "policy" keys would otherwise leave the last one chosen in silence.
TEST(ParsePolicyTest, RefusesAKeyGivenTwice) {
  EXPECT_EQ(ParseError("{\"policy\": [0, 1], \"policy\": [1, 0]}"),
            "p.json: duplicate key \"policy\"");
}

// Control bytes of a binary file are shown escaped and cut short, so that the
// message stays one printable line.
TEST(ParsePolicyTest, QuotesBinaryGarbagePrintably) {
  EXPECT_EQ(ParseError(std::string("\x7f"
                                   "ELF\x01\x02",
                                   6) +
                       " 0"),
            "p.json: entry 0 ('\\x7fELF\\x01\\x02') is not an action index");
  EXPECT_EQ(ParseError(std::string(100, 'x')),
            "p.json: state 0 has action '" + std::string(40, 'x') +
                "...', which the model does not have; its actions are left, "
                "down, right, up");
}

TEST(ParsePolicyTest, ReadsActionNames) {
  const DeterministicPolicy expected = {3, 1};
  EXPECT_EQ(ParsePolicy("[\"up\", \"down\"]", "p.json", 2, 4), expected);
  EXPECT_EQ(ParsePolicy("up down", "p.txt", 2, 4), expected);
  EXPECT_EQ(ParsePolicy("up\n1\n", "p.txt", 2, 4), expected);
}

// A row per state; a one-hot row is the deterministic policy it describes.
TEST(ParsePolicyTest, ReadsRowsOfProbabilities) {
  for (const char* text :
       {"[[0.5, 0, 0.5, 0], [0, 1, 0, 0]]", "[[0.5, 0, 0.5, 0], 1]",
        "{\"policy\": [[0.5, 0, 0.5, 0], \"down\"]}", "0.5 0 0.5 0\n0 1 0 0\n",
        "0.5 0 0.5 0\r\n0 1.0 0 0"}) {
    SCOPED_TRACE(text);
    const ParsedPolicy parsed = ParsePolicyText(text, "p", 2, kNames);
    EXPECT_FALSE(parsed.deterministic());
    EXPECT_EQ(parsed.first_spread_state, 0);
    EXPECT_TRUE(parsed.actions.empty());
    EXPECT_DOUBLE_EQ(parsed.probabilities.probability(0, 0), 0.5);
    EXPECT_DOUBLE_EQ(parsed.probabilities.probability(0, 2), 0.5);
    EXPECT_DOUBLE_EQ(parsed.probabilities.probability(1, 1), 1.0);
    EXPECT_DOUBLE_EQ(parsed.probabilities.probability(1, 0), 0.0);
  }
  const ParsedPolicy one_hot =
      ParsePolicyText("0 0 0 1\n0 1 0 0\n", "p", 2, kNames);
  ASSERT_TRUE(one_hot.deterministic());
  EXPECT_EQ(one_hot.actions, (DeterministicPolicy{3, 1}));
}

// Six decimals of 1/3 (summing to 0.999999) pass, and the row is rescaled to
// sum to 1.
TEST(ParsePolicyTest, RescalesRowsWithinTheTolerance) {
  const ParsedPolicy parsed = ParsePolicyText(
      "0.333333 0.333333 0.333333 0\n1 0 0 0\n", "p", 2, kNames);
  double sum = 0.0;
  for (const double p : parsed.probabilities.row(0)) sum += p;
  EXPECT_NEAR(sum, 1.0, 1e-15);
  EXPECT_EQ(ParseError("[[0.5, 0.4, 0, 0], 0]"),
            "p.json: state 0: probabilities sum to 0.9, not 1 (tolerance "
            "1e-05)");
}

TEST(ParsePolicyTest, NamesTheFaultOfARow) {
  EXPECT_EQ(ParseError("[[0.5, 0.5, 0], 0]"),
            "p.json: state 0 has 3 probabilities; the model has 4 actions "
            "(left, down, right, up)");
  EXPECT_EQ(ParseError("[1, [1.5, -0.5, 0, 0]]"),
            "p.json: state 1: action down has probability -0.5; "
            "probabilities must be finite and >= 0");
  EXPECT_EQ(ParseError("[1, [1, \"x\", 0, 0]]"),
            "p.json: state 1: entry 1 of its row (\"x\") is not a probability");
  EXPECT_EQ(ParseError("0.5 0.5 0 0\n"),
            "p.json: 1 rows of probabilities for a world of 2 states (one per "
            "state, terminal states included)");
  EXPECT_EQ(ParseError("0.5 0.5 0 0\n1e400 0 0 0\n"),
            "p.json: state 1: action left has probability inf; probabilities "
            "must be finite and >= 0");
}

TEST(ParsePolicyTest, NamesAnUnknownActionAndTheKnownOnes) {
  const std::string expected =
      "p.json: state 1 has action 'jump', which the model does not have; its "
      "actions are left, down, right, up";
  EXPECT_EQ(ParseError("left jump"), expected);
  EXPECT_EQ(ParseError("[\"left\", \"jump\"]"), expected);
  EXPECT_EQ(ParseError("[0, 4]"),
            "p.json: state 1 has action 4; actions are 0 to 3");
  EXPECT_EQ(ParseError("[0, 18446744073709551615]"),
            "p.json: entry 1 (18446744073709551615) is not an action index");
}

// 10^5 levels of nesting (a recursive dump overflowed the stack there) are
// read, quoted and destroyed, and the message stays one short line.
TEST(ParsePolicyTest, DeeplyNestedJsonIsQuotedShort) {
  constexpr size_t kDepth = 100000;
  const std::string arrays =
      std::string(kDepth, '[') + std::string(kDepth, ']');
  EXPECT_EQ(ParseError(arrays), "p.json: state 0: entry 0 of its row (" +
                                    std::string(37, '[') +
                                    "...) is not a probability");
  EXPECT_EQ(ParseError("{\"policy\": [" + arrays + "]}"),
            "p.json: state 0: entry 0 of its row (" + std::string(37, '[') +
                "...) is not a probability");
  EXPECT_EQ(ParseError("[{\"a\": " + arrays + "}]"),
            "p.json: entry 0 ({\"a\":" + std::string(32, '[') +
                "...) is not an action index");
}

// A row that is not all numbers is read as a row, and the message names the
// state and the value, not an entry of a valid line.
TEST(ParsePolicyTest, RowWithNanNamesItsState) {
  EXPECT_EQ(ParseError("0.5 0.5 0 0\nnan nan nan nan\n"),
            "p.json: state 1: action left has probability nan; probabilities "
            "must be finite and >= 0");
  EXPECT_EQ(ParseError("0.5 0.5 0 0\n0.5 x 0 0.5\n"),
            "p.json: state 1: entry 1 of its row ('x') is not a probability");
}

}  // namespace
}  // namespace bellman
