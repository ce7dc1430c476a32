#include <nlohmann/json.hpp>
#include <string>

#include "bellman/tests/cli_fixture.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// chain2.json: "go" reaches the terminal state with 0.9 (paying 1) and stays
// with 0.1, so V(start) = 0.9 / (1 - 0.1 gamma) under the optimal policy, and
// model-based LSTD with one-hot features is that value exactly.
// --plot draws f on the grid (a PNG the size of an 8x8 picture); a model
// without a grid is refused before any work, and so is an unknown extension.
TEST_F(CliTest, EvaluatePlotsTheLearnedValues) {
  const std::filesystem::path plot = dir_ / "f.png";
  const CommandResult result =
      Run("evaluate --method lstd --expected --plot " + plot.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(ReadFile(plot).substr(0, 8), "\x89PNG\r\n\x1a\n");
  ExpectFailure("evaluate --mdp " + JsonDataFile("chain2.json") + " --plot " +
                    plot.string(),
                1, "has no grid");
  ExpectFailure("evaluate --plot " + (dir_ / "f.gif").string(), 1,
                "a picture file must end in .png or .svg");
}

// A value of 1e300 in fixed decimals would be 300 digits: the tables of
// models without a grid (evaluate's f and V^pi, irl's R) switch to exponents.
// "go" ends the episode paying r = 1e300, so V(s0) = 1e300 exactly; "stay"
// pays nothing, and with l1 0 the LP puts +-rmax on the two states.
TEST_F(CliTest, TablesWriteHugeValuesWithExponents) {
  const std::string model =
      Write("huge.json",
            R"({"states": 2, "actions": 2, "transitions": [[0, 0, 1, 1.0, )"
            R"(1e300], [0, 1, 0, 1.0, 0]], "terminal": [1]})")
          .string();
  const CommandResult evaluated =
      Run("evaluate --method exact --gamma 0.5 --mdp " + model);
  ASSERT_EQ(evaluated.exit_code, 0) << evaluated.err;
  EXPECT_THAT(evaluated.out, HasSubstr("1.000e+300 1.000e+300"));
  const CommandResult inverted = Run("irl --rmax 1e200 --l1 0 --mdp " + model);
  ASSERT_EQ(inverted.exit_code, 0) << inverted.err;
  EXPECT_THAT(inverted.out, HasSubstr("-1.000e+200"));
  for (const std::string& out : {evaluated.out, inverted.out}) {
    EXPECT_THAT(out, Not(HasSubstr("0000000000"))) << out;
  }
}

TEST_F(CliTest, EvaluateLstdOnTheModelIsTheClosedForm) {
  const CommandResult result =
      Run("evaluate --method lstd --expected --format json --mdp " +
          JsonDataFile("chain2.json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = nlohmann::json::parse(result.out);
  EXPECT_NEAR(json["values"][0].get<double>(), 0.9 / (1.0 - 0.09), 1e-12);
  EXPECT_NEAR(json["exact_values"][0].get<double>(), 0.9 / (1.0 - 0.09), 1e-12);
  EXPECT_LT(json["errors"]["sup"].get<double>(), 1e-12);
  EXPECT_TRUE(json["bound_holds"].get<bool>());
  // The model's expectation, not samples, under the uniform nu.
  EXPECT_EQ(json["nu"], "expected-uniform");
  EXPECT_EQ(json["samples"], 0);
}

// The exact V^pi is judged under the uniform nu (--nu, which draws samples,
// does not apply to it); its errors against itself are 0 and c = 0.
TEST_F(CliTest, EvaluateExactReportsTheUniformNu) {
  const CommandResult result =
      Run("evaluate --world frozenlake4x4 --method exact --format json");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = nlohmann::json::parse(result.out);
  EXPECT_EQ(json["nu"], "uniform");
  EXPECT_EQ(json["samples"], 0);
  // 1e-12: the rounding of the sparse LU on 16 states.
  EXPECT_LT(json["bellman_error"].get<double>(), 1e-12);
  const auto weights = json["state_weights"].get<std::vector<double>>();
  EXPECT_EQ(weights[15], 0.0);  // G is terminal
  EXPECT_DOUBLE_EQ(weights[0], 1.0 / 15.0);
}

// Every run reports the errors, c and the bound, and the bound holds (eq. 14);
// the fields are consistent with the arrays printed beside them.
TEST_F(CliTest, EvaluateJsonReportsErrorsAndTheBound) {
  for (const char* method : {"td", "fitted-td", "lstd"}) {
    SCOPED_TRACE(method);
    const CommandResult result =
        Run(std::string("evaluate --world frozenlake4x4 --samples 20000 "
                        "--features poly:2 --format json --method ") +
            method);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const nlohmann::json json = nlohmann::json::parse(result.out);
    EXPECT_EQ(json["method"], method);
    EXPECT_EQ(json["features"], "poly:2");
    EXPECT_EQ(json["samples"], 20000);
    EXPECT_EQ(json["seed"], 1);
    const auto values = json["values"].get<std::vector<double>>();
    const auto exact = json["exact_values"].get<std::vector<double>>();
    ASSERT_EQ(values.size(), 16u);
    double sup = 0.0;
    for (size_t s = 0; s < values.size(); ++s) {
      sup = std::max(sup, std::abs(values[s] - exact[s]));
    }
    EXPECT_DOUBLE_EQ(json["errors"]["sup"].get<double>(), sup);
    EXPECT_LE(json["errors"]["nu_weighted"].get<double>(), sup);
    EXPECT_NEAR(json["bound"].get<double>(),
                json["bellman_error"].get<double>() / (1.0 - 0.9), 1e-12);
    EXPECT_TRUE(json["bound_holds"].get<bool>());
    EXPECT_FALSE(json.contains("seconds"));
  }
}

TEST_F(CliTest, EvaluateJsonIsTheSameForTheSameSeed) {
  const std::string args =
      "evaluate --world frozenlake4x4 --samples 5000 --policy-kind uniform "
      "--nu replay --format json";
  const CommandResult first = Run(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(Run(args).out, first.out);
  EXPECT_NE(Run(args + " --seed 2").out, first.out);
  const CommandResult timed = Run(args + " --timings");
  EXPECT_TRUE(nlohmann::json::parse(timed.out).contains("seconds"));
}

TEST_F(CliTest, EvaluateTextDrawsBothValueGrids) {
  const CommandResult result =
      Run("evaluate --world frozenlake4x4 --samples 20000");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("f(s)"));
  EXPECT_THAT(result.out, HasSubstr("V^pi(s)"));
  EXPECT_THAT(result.out, HasSubstr("bound c/(1-gamma)"));
  EXPECT_THAT(result.out, HasSubstr("holds"));
  EXPECT_EQ(result.err, "");
}

TEST_F(CliTest, EvaluateHelpTeachesTheMethods) {
  const CommandResult result = Run("evaluate --help");
  EXPECT_EQ(result.exit_code, 0);
  for (const char* word : {"fitted-td", "lstd", "poly:D", "rbf:K", "on-policy",
                           "soft-l1", "--seed"}) {
    EXPECT_THAT(result.out, HasSubstr(word)) << word;
  }
}

TEST_F(CliTest, EvaluateRejectsBadInputWithOneLine) {
  ExpectFailure("evaluate --samples 0", 1, "--samples must be an integer");
  ExpectFailure("evaluate --samples -5", 1, "--samples must be an integer");
  ExpectFailure("evaluate --step-size 0", 1, "step size");
  ExpectFailure("evaluate --step-size -0.1", 1, "step size");
  ExpectFailure("evaluate --nu on-policy --horizon 0", 1, "horizon");
  ExpectFailure("evaluate --gamma 1", 1, "gamma");
  ExpectFailure("evaluate --features poly:0", 1, "degree");
  ExpectFailure("evaluate --features splines", 1, "unknown family");
  ExpectFailure(
      "evaluate --features poly:2 --mdp " + JsonDataFile("chain2.json"), 1,
      "need a grid world");
  ExpectFailure("evaluate --method lstd --features nn:4", 1,
                "needs linear features");
  ExpectFailure("evaluate --method mc", 1, "unknown evaluation method 'mc'");
  ExpectFailure("evaluate --nu everywhere", 1, "unknown state distribution");
  ExpectFailure("evaluate --method fitted-td --loss cauchy", 1, "unknown loss");
  const std::string rows = Write("rows.txt", "1\n2\n3\n").string();
  ExpectFailure("evaluate --world frozenlake4x4 --features file:" + rows, 1,
                "3 rows of features for a model of 16 states");
  const std::string nan = Write("nan.txt", "1\nnan\n").string();
  ExpectFailure("evaluate --world frozenlake4x4 --features file:" + nan, 1,
                "nan.txt:2: 'nan' is not a finite number");
  const std::string policy = Write("policy.json", "[0, 1, 2]").string();
  ExpectFailure("evaluate --world frozenlake4x4 --policy " + policy, 1,
                "policy");
  ExpectFailure("evaluate --policy " + policy + " --policy-kind uniform", 1,
                "not both");
}

// Features 1e-3 at S and 1e306 elsewhere, with episodes of one step from S
// (--horizon 1) on a lake that pays for frozen cells: the first regression
// puts theta near 1e3 and the next targets overflow. The command says fitted
// TD diverged, on one line, and writes no output file.
TEST_F(CliTest, EvaluateReportsFittedTdDivergence) {
  std::string rows = "1e-3\n";
  for (int s = 1; s < 16; ++s) rows += "1e306\n";
  const std::string features = Write("huge.txt", rows).string();
  const std::string out = (dir_ / "out.json").string();
  ExpectFailure(
      "evaluate --world frozenlake4x4 --reward-frozen 1 --method "
      "fitted-td --nu on-policy --horizon 1 --samples 1000 "
      "--features file:" +
          features + " --output " + out,
      1,
      "fitted-td diverged: the projected Bellman residuals are not finite "
      "after 1 outer step");
  EXPECT_FALSE(std::filesystem::exists(out));
}

// Fitted TD that runs out of outer steps still writes its answer, warns on
// stderr and exits with 3.
TEST_F(CliTest, EvaluateFittedTdIterationLimitExitsWithThree) {
  const CommandResult result =
      Run("evaluate --world frozenlake4x4 --method fitted-td --samples 5000 "
          "--max-outer-iterations 2 --format json");
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_THAT(result.err, HasSubstr("warning"));
  const nlohmann::json json = nlohmann::json::parse(result.out);
  EXPECT_EQ(json["termination"], "iteration-limit");
  EXPECT_THAT(result.out, Not(HasSubstr("\"seconds\"")));
}

}  // namespace
}  // namespace bellman
