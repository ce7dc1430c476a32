#include "bellman/tools/cli/policy_source.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "bellman/mdp/base/error.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

std::string ParseError(const std::string& text) {
  try {
    ParsePolicy(text, "p.json", 2, 4);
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
  EXPECT_THAT(ParseError("[1e400, 0]"), HasSubstr("p.json: not valid JSON: "));
  EXPECT_THAT(ParseError("{\"world\":1e400, \"policy\": [0, 0]}"),
              HasSubstr("number overflow"));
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
            "p.json: entry 0 ('" + std::string(24, 'x') +
                "...') is not an action index");
}

}  // namespace
}  // namespace bellman
