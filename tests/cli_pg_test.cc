// End-to-end tests of `bellman pg`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bellman/algorithms/learning/policy_gradient.h"
#include "bellman/tests/cli_fixture.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

constexpr char kSmallRun[] =
    "pg --world frozenlake4x4 --horizon 20 --iterations 50 --episodes 10";

TEST_F(CliTest, PgTrainsAndDrawsThePolicy) {
  const CommandResult result = Run(kSmallRun);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("Learning curve"));
  EXPECT_THAT(result.out, HasSubstr("Learned policy"));
  EXPECT_THAT(result.out, HasSubstr("finite-horizon optimum"));
  EXPECT_EQ(result.err, "");
}

// On a terminal (a pseudo-terminal from script(1), util-linux) training shows
// a progress line on stderr, rewritten in place and cleared at the end; with
// --quiet, or when stderr is not a terminal (every other test here), nothing.
TEST_F(CliTest, PgShowsProgressOnlyOnATerminal) {
  const std::string pg =
      "pg --world frozenlake4x4 --horizon 20 --iterations 400 --episodes 10 "
      "--format json --output " +
      (dir_ / "pg.json").string();
  const CommandResult shown = RunOnTerminal(pg);
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_THAT(shown.out, HasSubstr("\rpolicy gradient: 100/400 steps (25%)"));
  EXPECT_THAT(shown.out, HasSubstr("steps/s"));
  EXPECT_THAT(shown.out, HasSubstr("\r\033[K"));  // cleared at the end
  EXPECT_TRUE(nlohmann::json::parse(ReadFile(dir_ / "pg.json")).is_object());
  const CommandResult quiet = RunOnTerminal(pg + " --quiet");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.out, "");
}

// --plot draws the learning curve: an SVG with the curve of the exact J's gap
// to the optimum (tests/cli_plot_test.cc checks its points); a file it cannot
// draw is refused before any work.
TEST_F(CliTest, PgPlotsTheLearningCurve) {
  const std::filesystem::path plot = dir_ / "curve.svg";
  const CommandResult result =
      Run(std::string(kSmallRun) + " --plot " + plot.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string svg = ReadFile(plot);
  size_t curves = 0;
  for (size_t at = svg.find("class=\"curve\""); at != std::string::npos;
       at = svg.find("class=\"curve\"", at + 1)) {
    ++curves;
  }
  EXPECT_EQ(curves, 1u);
  ExpectFailure(
      std::string(kSmallRun) + " --plot " + (dir_ / "curve.jpg").string(), 1,
      "a picture file must end in .png or .svg");
  ExpectFailure(std::string(kSmallRun) + " --check --plot " + plot.string(), 1,
                "--plot draws the learning curve, which --check has not");
}

// The JSON is the library's answer: the same training with the same options
// gives the same final parameters, and the optimum is backward induction's.
TEST_F(CliTest, PgJsonMatchesTheLibraryAndIsDeterministic) {
  const std::string args = std::string(kSmallRun) + " --format json";
  const CommandResult first = Run(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(Run(args).out, first.out);
  const nlohmann::json json = nlohmann::json::parse(first.out);
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  PolicyGradientOptions options;
  options.horizon = 20;
  options.iterations = 50;
  options.episodes_per_step = 10;
  const PolicyGradientResult expected = TrainPolicyGradient(mdp, options);
  EXPECT_EQ(json["theta"].get<std::vector<double>>(), expected.theta_s_a);
  EXPECT_EQ(json["exact_objective"].get<double>(), expected.exact_objective);
  EXPECT_EQ(json["optimum"].get<double>(),
            ComputeFiniteHorizonOptimum(mdp, 20).objective);
  EXPECT_EQ(json["learning_curve"].size(), 51u);
  EXPECT_FALSE(json.contains("seconds"));
  const nlohmann::json timed =
      nlohmann::json::parse(Run(args + " --timings").out);
  EXPECT_TRUE(timed.contains("seconds"));
}

// --exact-every 0 spares the learning curve's exact J, not the answer's: the
// same training reports the same J of its learned policy (the exact J plays
// no part in the steps), its curve has no exact point, and it has no picture
// to draw. Every estimator but eq. 10's says it uses no baseline.
TEST_F(CliTest, PgWithoutTheCurvesExactJStillReportsTheGap) {
  const std::string args = std::string(kSmallRun) + " --format json";
  const CommandResult every = Run(args);
  const CommandResult never = Run(args + " --exact-every 0");
  ASSERT_EQ(every.exit_code, 0) << every.err;
  ASSERT_EQ(never.exit_code, 0) << never.err;
  const nlohmann::json with_curve = nlohmann::json::parse(every.out);
  const nlohmann::json without = nlohmann::json::parse(never.out);
  EXPECT_EQ(without["theta"], with_curve["theta"]);
  ASSERT_TRUE(without["exact_objective"].is_number());
  EXPECT_EQ(without["exact_objective"], with_curve["exact_objective"]);
  EXPECT_EQ(without["relative_gap"], with_curve["relative_gap"]);
  for (const nlohmann::json& point : without["learning_curve"]) {
    EXPECT_TRUE(point["exact_objective"].is_null()) << point;
  }
  ExpectFailure(std::string(kSmallRun) + " --exact-every 0 --plot " +
                    (dir_ / "curve.svg").string(),
                1, "which --exact-every 0 does not compute");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "curve.svg"));
  EXPECT_THAT(Run(std::string(kSmallRun) + " --estimator reward-to-go").out,
              HasSubstr("reward-to-go estimator, no baseline,"));
  EXPECT_THAT(Run(std::string(kSmallRun) + " --baseline td").out,
              HasSubstr("baseline estimator, td baseline,"));
  EXPECT_EQ(nlohmann::json::parse(
                Run(args + " --estimator full-return").out)["baseline"],
            "none");
}

// --check: the exact gradient is the model's, and each estimate is within
// its own error scale of it (the expected |g - grad|^2 is the variance of
// the mean, so 5 times its square root is a loose bound); the baseline has
// the smallest variance on this lake.
TEST_F(CliTest, PgCheckComparesEstimatorsWithTheExactGradient) {
  const CommandResult result =
      Run("pg --check --world frozenlake4x4 --horizon 15 --check-episodes "
          "2000 --format json");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = nlohmann::json::parse(result.out);
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const ExactPolicyGradient exact =
      ComputeExactPolicyGradient(mdp, StochasticPolicy(16, 4), 15);
  EXPECT_EQ(json["exact_gradient"].get<std::vector<double>>(),
            exact.gradient_s_a);
  ASSERT_EQ(json["estimators"].size(), 3u);
  for (const nlohmann::json& row : json["estimators"]) {
    SCOPED_TRACE(row["estimator"].get<std::string>());
    EXPECT_LT(row["error_norm"].get<double>(),
              5.0 * std::sqrt(row["variance_of_mean"].get<double>()));
  }
  EXPECT_LT(json["estimators"][2]["total_variance"].get<double>(),
            json["estimators"][0]["total_variance"].get<double>());
  const CommandResult text =
      Run("pg --check --world frozenlake4x4 --horizon 15");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("reward-to-go"));
  EXPECT_THAT(text.out, HasSubstr("var of mean"));
}

TEST_F(CliTest, PgRejectsBadInput) {
  ExpectFailure("pg --horizon 0", 1, "--horizon must be an integer from 1");
  ExpectFailure("pg --horizon -3", 1, "--horizon must be an integer from 1");
  ExpectFailure("pg --episodes 0", 1, "--episodes must be an integer from 2");
  ExpectFailure("pg --step-size 0", 1, "step size must be a number > 0");
  ExpectFailure("pg --step-size -1", 1, "step size must be a number > 0");
  ExpectFailure("pg --step-decay -1", 1, "step decay");
  ExpectFailure("pg --iterations -1", 1,
                "--iterations must be an integer from 0 to 2^31 - 1");
  ExpectFailure("pg --gamma 1.5", 1, "gamma must be in (0, 1]");
  ExpectFailure("pg --estimator reinforce", 1, "unknown estimator");
  ExpectFailure("pg --baseline learned", 1, "unknown baseline");
  ExpectFailure("pg --step-limit -1", 1, "step limit");
  ExpectFailure("pg --ascent adam", 1, "unknown ascent");
  ExpectFailure("pg --check --check-episodes 1", 1, "--check-episodes");
  ExpectFailure("pg --format xml", 1, "format");
  ExpectFailure("pg --horizon abc", 1, "--horizon must be an integer");
}

}  // namespace
}  // namespace bellman
