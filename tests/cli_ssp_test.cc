// gamma = 1 as a stochastic shortest path on the command line, Russell &
// Norvig's 4x3 world, and a model file's discount as every command's default
// --gamma.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bellman/tests/cli_fixture.h"
#include "bellman/tests/read_file.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::json;

class CliShortestPathTest : public CliTest {
 protected:
  Json RunJson(const std::string& args) {
    const CommandResult result = Run(args + " --format json");
    EXPECT_EQ(result.exit_code, 0) << args << "\n" << result.err;
    return result.exit_code == 0 ? Json::parse(result.out) : Json::object();
  }
  // A file of tests/data/errors, from wherever the test runs.
  static std::string Data(const std::string& name) {
    return (SourceDir() / "tests/data/errors" / name).string();
  }
};

// AIMA (3rd ed.) Figure 17.3, rows from the top, 0 where the book shows the
// wall or a terminal square (Bellman pays +1 and -1 on arrival, so their own
// values are 0): printed to 3 decimals, hence the tolerance of 0.0005.
constexpr double kFigure17_3[12] = {0.812, 0.868, 0.918, 0.0,   0.762, 0.0,
                                    0.660, 0.0,   0.705, 0.655, 0.611, 0.388};

TEST_F(CliShortestPathTest, EveryPlannerThatTakesGammaOneGivesTheBooksValues) {
  for (const std::string algorithm :
       {"value-iteration", "gauss-seidel", "policy-iteration", "lp"}) {
    SCOPED_TRACE(algorithm);
    // Policy iteration and the LP are exact and take no tolerance.
    const bool sweeps =
        algorithm == "value-iteration" || algorithm == "gauss-seidel";
    const Json solved =
        RunJson("solve --world aima4x3 --gamma 1 --algorithm " + algorithm +
                (sweeps ? " --tolerance 1e-10" : ""));
    ASSERT_EQ(solved["values"].size(), 12u);
    for (int s = 0; s < 12; ++s) {
      EXPECT_NEAR(solved["values"][s].get<double>(), kFigure17_3[s], 0.0005)
          << "state " << s;
    }
    // Figure 17.2 (a): left 0, down 1, right 2, up 3; terminal states 0.
    EXPECT_EQ(solved["policy"], Json({2, 2, 2, 0, 3, 0, 3, 0, 3, 0, 0, 0}));
    EXPECT_EQ(solved["converged"], true);
    // No bound at gamma = 1: none is claimed.
    EXPECT_TRUE(solved["bound"].is_null());
    EXPECT_TRUE(solved["policy_loss_bound"].is_null());
  }
}

TEST_F(CliShortestPathTest, GammaOneRefusalsNameTheReason) {
  ExpectFailure(
      "solve --world aima4x3 --gamma 1 --algorithm "
      "modified-policy-iteration",
      1,
      "modified-policy-iteration at gamma = 1 needs every policy to "
      "reach a terminal state, which this model's do not; use "
      "value-iteration, gauss-seidel, policy-iteration or lp");
  ExpectFailure(
      "solve --gamma 1 --mdp " + Data("ssp_trapped.json"), 1,
      "gamma = 1 needs a policy that reaches a terminal state from every "
      "state, but from 1 state (first: pit) no policy does; use gamma < 1");
  ExpectFailure("solve --gamma 1 --mdp " + Data("ssp_free_loop.json"), 1,
                "a policy can stay for ever among 2 states taking action "
                "circle in state there, whose reward 0.5 is not negative");
}

// A JSON model's "discount", like a Cassandra file's, is the default --gamma
// of every command that reads a model, and --gamma given wins.
constexpr const char* kWalk = R"({"states": 3, "actions": 2, "discount": 0.5,
 "transitions": [[0, 0, 1, 0.5, 0.0], [0, 0, 2, 0.5, 1.0], [1, 0, 2, 1.0, 1.0],
                 [0, 1, 0, 1.0, 0.0], [1, 1, 0, 1.0, 0.0]],
 "terminal": [2]})";

TEST_F(CliShortestPathTest, TheFilesDiscountIsEveryCommandsDefault) {
  const std::string model = " --mdp " + Write("walk.json", kWalk).string();
  const std::vector<std::string> commands = {"solve",
                                             "irl",
                                             "evaluate --method exact",
                                             "pg --iterations 2 --episodes 4",
                                             "simulate --episodes 100",
                                             "learn --steps 1000"};
  for (const std::string& command : commands) {
    SCOPED_TRACE(command);
    EXPECT_EQ(RunJson(command + model)["gamma"], 0.5);
    EXPECT_EQ(RunJson(command + model + " --gamma 0.75")["gamma"], 0.75);
  }
  for (const std::string gamma : {"", " --gamma 0.75"}) {
    const std::filesystem::path out = dir_ / "report";
    const CommandResult report = Run("report --quiet --pg-iterations 2 --out " +
                                     out.string() + model + gamma);
    ASSERT_EQ(report.exit_code, 0) << report.err;
    EXPECT_EQ(Json::parse(ReadFile(out / "results.json"))["gamma"],
              gamma.empty() ? 0.5 : 0.75);
  }
  // The value under the file's discount: V(0) = 0.5 * 1 + 0.5 * 0.5 * 1.
  EXPECT_NEAR(RunJson("solve --tolerance 1e-12" + model)["values"][0], 0.75,
              1e-9);
}

// A file's discount that a command cannot take is refused as --gamma is.
TEST_F(CliShortestPathTest, AFilesDiscountIsCheckedAsGammaIs) {
  ExpectFailure("irl --mdp " + Data("json_discount_one.json"), 1,
                "IRL needs gamma in [0, 1)");
  ExpectFailure("solve --mdp " + Data("json_bad_discount.json"), 1,
                "json_bad_discount.json: \"discount\" must be a number in "
                "[0, 1], got 1.5");
}

// The discount crosses formats: json -> cassandra -> json and json -> json
// keep it, csv has none and says so; --gamma writes or replaces it.
TEST_F(CliShortestPathTest, ConvertCarriesTheDiscount) {
  const std::string walk = Write("walk.json", kWalk).string();
  const std::string mdp = (dir_ / "walk.mdp").string();
  ASSERT_EQ(Run("convert --mdp " + walk + " -o " + mdp).exit_code, 0);
  EXPECT_THAT(ReadFile(mdp), HasSubstr("discount: 0.5\n"));
  const CommandResult back = Run("convert --mdp " + mdp + " --to json");
  ASSERT_EQ(back.exit_code, 0) << back.err;
  EXPECT_EQ(Json::parse(back.out)["discount"], 0.5);
  EXPECT_EQ(
      Json::parse(Run("convert --mdp " + walk + " --to json").out)["discount"],
      0.5);
  EXPECT_EQ(
      Json::parse(
          Run("convert --world aima4x3 --to json --gamma 1").out)["discount"],
      1);
  EXPECT_FALSE(Json::parse(Run("convert --world aima4x3 --to json").out)
                   .contains("discount"));
  const CommandResult csv = Run("convert --mdp " + walk + " --to csv");
  EXPECT_EQ(csv.exit_code, 0);
  EXPECT_THAT(csv.err, HasSubstr("the discount 0.5 of " + walk +
                                 " is not written: the csv format has none"));
  // The 4x3 world at its book's gamma, through a file: the same values.
  const std::string aima = (dir_ / "aima.json").string();
  ASSERT_EQ(Run("convert --world aima4x3 --gamma 1 -o " + aima).exit_code, 0);
  const Json solved = RunJson("solve --tolerance 1e-10 --mdp " + aima);
  EXPECT_EQ(solved["gamma"], 1);
  EXPECT_NEAR(solved["values"][8].get<double>(), 0.705, 0.0005);
}

// Each command's --help says where its default discount comes from.
TEST_F(CliShortestPathTest, HelpSaysTheFilesDiscountIsTheDefault) {
  for (const std::string command :
       {"solve", "irl", "evaluate", "pg", "report", "simulate", "learn"}) {
    const CommandResult help = Run(command + " --help");
    EXPECT_EQ(help.exit_code, 0);
    // The help wraps its lines: compare with every run of spaces as one.
    std::string words;
    for (const char c : help.out) {
      const bool space = std::isspace(static_cast<unsigned char>(c));
      if (!space || (!words.empty() && words.back() != ' ')) {
        words += space ? ' ' : c;
      }
    }
    EXPECT_THAT(words, HasSubstr("a --mdp file's own discount (cassandra "
                                 "`discount:`, json \"discount\") replaces "
                                 "the default, and --gamma given wins"))
        << command;
  }
}

}  // namespace
}  // namespace bellman
