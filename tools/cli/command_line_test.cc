#include "bellman/tools/cli/command_line.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"

namespace bellman {
namespace {

namespace po = boost::program_options;
using internal::ParseWrittenInteger;

// Ways of writing the integer whose decimal digits are `digits` (no sign, no
// leading zero), built from the digits alone.
std::vector<std::string> Spellings(const std::string& digits) {
  std::vector<std::string> forms = {digits,         "+" + digits, digits + ".0",
                                    digits + ".",   "0" + digits, digits + "e0",
                                    digits + "0e-1"};
  // d.ddd e+(n-1): the point after the first digit.
  const size_t exponent = digits.size() - 1;
  forms.push_back(digits.substr(0, 1) + "." + digits.substr(1) + "e+" +
                  std::to_string(exponent));
  forms.push_back("." + digits + "E" + std::to_string(digits.size()));
  // Trailing zeros written as an exponent.
  const size_t last = digits.find_last_not_of('0');
  if (last + 1 < digits.size()) {
    forms.push_back(digits.substr(0, last + 1) + "e" +
                    std::to_string(digits.size() - last - 1));
  }
  return forms;
}

TEST(ParseWrittenIntegerTest, EverySpellingOfAnIntegerReadsAsIt) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    // Magnitudes of every size, and round ones (trailing zeros).
    uint64_t value = rng() >> (rng() % 64);
    if (trial % 3 == 0) value -= value % 1000;
    if (value == 0) continue;
    const std::string digits = std::to_string(value);
    for (const std::string& form : Spellings(digits)) {
      SCOPED_TRACE(form);
      const auto written = ParseWrittenInteger(form);
      ASSERT_TRUE(written.has_value());
      EXPECT_FALSE(written->negative);
      EXPECT_EQ(written->magnitude, value);
      const auto negative = ParseWrittenInteger("-" + form);
      if (form[0] == '+') continue;
      ASSERT_TRUE(negative.has_value());
      EXPECT_TRUE(negative->negative);
      EXPECT_EQ(negative->magnitude, value);
    }
    // Not integers: a fraction left over, or one too many.
    EXPECT_FALSE(ParseWrittenInteger(digits + ".5"));
    EXPECT_FALSE(
        ParseWrittenInteger(digits + "e-" + std::to_string(digits.size())));
  }
}

TEST(ParseWrittenIntegerTest, RefusesWhatIsNoIntegerOrTooLarge) {
  for (const char* text : {"",
                           "+",
                           "-",
                           ".",
                           "e5",
                           "1e",
                           "1e+",
                           "1.5",
                           "0x10",
                           "1,000",
                           " 1",
                           "1 ",
                           "inf",
                           "nan",
                           "1e-1",
                           "2..0",
                           "1e1.5",
                           "--1",
                           "+-1",
                           "18446744073709551616",
                           "1.8446744073709551616e19",
                           "1e20",
                           "99999999999999999999999"}) {
    EXPECT_FALSE(ParseWrittenInteger(text)) << text;
  }
  EXPECT_EQ(ParseWrittenInteger("18446744073709551615")->magnitude,
            std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(ParseWrittenInteger("0e999999999999")->magnitude, 0u);
  EXPECT_EQ(ParseWrittenInteger("1000e-3")->magnitude, 1u);
  EXPECT_FALSE(ParseWrittenInteger("-0")->negative);
}

// IntegerValue on a real command line, at the edges of each type.
template <typename Integer>
Integer Parse(const std::string& text, Integer min, Integer max) {
  Integer value = 0;
  po::options_description options = OptionGroup("");
  options.add_options()("n", IntegerValue(&value, min, max), "");
  po::variables_map variables;
  ParseSubcommand({"--n", text}, options, "", "", variables);
  return value;
}

TEST(IntegerValueTest, KeepsEveryValueOfItsTypeAndRefusesTheRest) {
  using Limits64 = std::numeric_limits<int64_t>;
  EXPECT_EQ(
      Parse<int64_t>("-9223372036854775808", Limits64::min(), Limits64::max()),
      Limits64::min());
  EXPECT_EQ(
      Parse<int64_t>("9223372036854775807", Limits64::min(), Limits64::max()),
      Limits64::max());
  EXPECT_EQ(Parse<int>("-2e3", -5000, 5), -2000);
  EXPECT_EQ(Parse<uint64_t>("1.8446744073709551615e19", 0,
                            std::numeric_limits<uint64_t>::max()),
            std::numeric_limits<uint64_t>::max());
  EXPECT_THAT(
      [] {
        Parse<int64_t>("-9223372036854775809", Limits64::min(),
                       Limits64::max());
      },
      ::testing::ThrowsMessage<InvalidInput>(
          ::testing::StrEq("--n must be an integer from -2^63 to 2^63 - 1, got "
                           "'-9223372036854775809'")));
  EXPECT_THAT([] { Parse<int>("6", -5000, 5); },
              ::testing::ThrowsMessage<InvalidInput>(::testing::StrEq(
                  "--n must be an integer from -5000 to 5, got '6'")));
  EXPECT_THAT([] { Parse<uint64_t>("-1", 0, 10); },
              ::testing::ThrowsMessage<InvalidInput>(::testing::StrEq(
                  "--n must be an integer from 0 to 10, got '-1'")));
}

TEST(OptionScopesTest, RefusesOnlyGivenOptionsOutsideTheirScope) {
  int sweeps = 20;
  std::string algorithm = "value-iteration";
  po::options_description options = OptionGroup("");
  options.add_options()("sweeps", IntegerValue(&sweeps, 1)->default_value(20),
                        "")(
      "algorithm", po::value(&algorithm)->default_value(algorithm), "");
  OptionScopes scopes;
  scopes.Restrict({"sweeps"}, "applies only with --algorithm mpi",
                  [&] { return algorithm == "mpi"; });
  const auto check = [&](const std::vector<std::string>& args) {
    po::variables_map variables;
    ParseSubcommand(args, options, "", "", variables);
    scopes.Check(variables);
  };
  EXPECT_NO_THROW(check({}));  // the default is not the user's
  EXPECT_NO_THROW(check({"--algorithm", "mpi", "--sweeps", "3"}));
  EXPECT_THAT(
      [&] {
        check({"--sweeps", "3"});
      },
      ::testing::ThrowsMessage<InvalidInput>(
          ::testing::StrEq("--sweeps applies only with --algorithm mpi")));
}

}  // namespace
}  // namespace bellman
