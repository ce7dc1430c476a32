// The LP commands over magnitudes from 1e-300 to 1e300, on every backend
// compiled in, as processes: CLP's assertions abort the process that hits
// them, so only a separate process can show that none is reached. Every run
// must either answer, with the answer the scaling law predicts, or fail with
// one line and exit 1; never abort (exit 134) or hang.
//
// Oracles. solve: multiplying every reward by c multiplies V* by c, and V* of
// the unscaled rewards comes from policy iteration in this process (exact
// evaluations), so V_lp / c must match it to 1e-6 of its largest value (the
// backends' 1e-7 relative tolerance, with room). irl: R and the objective at
// rmax c are c times those at rmax 1 (the LP is homogeneous in rmax), and for
// l1 above 2 N / (1 - gamma) = 300 on the 4x4 lake R = 0.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tests/cli_fixture.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::StartsWith;

const double kMagnitudes[] = {1e-300, 1e-200, 1e-100, 1e-25, 1e-20, 1e20,
                              1e25,   1e30,   1e100,  1e200, 1e300};

class LpMagnitudeTest : public CliTest {
 protected:
  std::vector<std::string> Backends() {
    const CommandResult result = Run("backends --format json");
    EXPECT_EQ(result.exit_code, 0) << result.err;
    return nlohmann::json::parse(result.out)["backends"];
  }

  // Runs args; on success returns the JSON, on failure checks the one line.
  nlohmann::json RunJson(const std::string& command, const std::string& args) {
    SCOPED_TRACE(command + " " + args);
    const CommandResult result =
        Run(command + " --quiet --format json " + args);
    EXPECT_TRUE(result.exit_code == 0 || result.exit_code == 1)
        << "exit " << result.exit_code << ": " << result.err;
    if (result.exit_code != 0) {
      EXPECT_THAT(result.err, StartsWith("bellman " + command + ": error: "));
      EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1)
          << result.err;
      return nullptr;
    }
    return nlohmann::json::parse(result.out);
  }
};

TEST_F(LpMagnitudeTest, SolveScalesWithTheRewards) {
  const std::vector<std::string> backends = Backends();
  // The course's rewards with a step cost, and their negation (the law holds
  // for c > 0 only: a max does not commute with a change of sign).
  for (const double sign : {1.0, -1.0}) {
    FrozenLakeDynamics dynamics;
    dynamics.reward_frozen = -0.04 * sign;
    dynamics.reward_hole = -sign;
    dynamics.reward_goal = sign;
    PlanningOptions oracle;
    oracle.algorithm = PlanningAlgorithm::kPolicyIteration;
    const std::vector<double> reference =
        Plan(BuildFrozenLake(FrozenLake4x4Map(), dynamics), oracle).values;
    double largest = 0.0;
    for (const double v : reference) largest = std::max(largest, std::abs(v));
    for (const std::string& backend : backends) {
      for (const double c : kMagnitudes) {
        const std::string args = internal::StrFormat(
            "--world frozenlake4x4 --algorithm lp --lp-backend %s "
            "--reward-frozen %.17g --reward-hole %.17g --reward-goal %.17g",
            backend.c_str(), dynamics.reward_frozen * c,
            dynamics.reward_hole * c, dynamics.reward_goal * c);
        SCOPED_TRACE(args);
        const nlohmann::json json = RunJson("solve", args);
        // Every reward is a finite double and V* = c V*(1) is too: no
        // refusal is right here.
        ASSERT_FALSE(json.is_null());
        const std::vector<double> values = json["values"];
        ASSERT_EQ(values.size(), reference.size());
        for (size_t s = 0; s < values.size(); ++s) {
          EXPECT_NEAR(values[s] / c, reference[s], 1e-6 * largest)
              << "state " << s;
        }
      }
    }
  }
}

// gamma from 1e-300 to 1 - 1e-9, and LP limits at their extremes: an answer
// or one line, on each backend.
TEST_F(LpMagnitudeTest, SolveAtExtremeGammaAndLimits) {
  for (const std::string& backend : Backends()) {
    for (const char* extra :
         {"--gamma 1e-300", "--gamma 1e-20", "--gamma 0.999999",
          "--gamma 0.999999999", "--lp-time-limit 1e300",
          "--lp-time-limit 1e-300", "--lp-time-limit inf",
          "--lp-iteration-limit 2147483647", "--lp-iteration-limit 0"}) {
      const nlohmann::json json = RunJson(
          "solve", "--world frozenlake4x4 --algorithm lp --lp-backend " +
                       backend + " " + extra);
      if (!json.is_null()) {
        EXPECT_TRUE(json["converged"].get<bool>()) << extra;
      }
    }
  }
}

TEST_F(LpMagnitudeTest, IrlScalesWithRmax) {
  for (const std::string& backend : Backends()) {
    const std::string common =
        "--world frozenlake4x4 --lp-backend " + backend + " ";
    const nlohmann::json unit = RunJson("irl", common);
    ASSERT_FALSE(unit.is_null());
    const double objective = unit["objective"];
    const std::vector<double> reward = unit["reward"];
    for (const double c : kMagnitudes) {
      const std::string args = common + internal::StrFormat("--rmax %.17g", c);
      SCOPED_TRACE(args);
      const nlohmann::json json = RunJson("irl", args);
      ASSERT_FALSE(json.is_null());
      EXPECT_NEAR(json["objective"].get<double>() / c, objective,
                  1e-7 * objective);
      EXPECT_TRUE(json["expert_optimal"].get<bool>());
      const std::vector<double> scaled = json["reward"];
      ASSERT_EQ(scaled.size(), reward.size());
      for (size_t s = 0; s < reward.size(); ++s) {
        EXPECT_NEAR(scaled[s] / c, reward[s], 1e-9) << "state " << s;
      }
    }
  }
}

TEST_F(LpMagnitudeTest, IrlAtExtremeL1) {
  for (const std::string& backend : Backends()) {
    for (const double l1 : {1e-300, 1e-25, 301.0, 1e25, 1e100, 1e300}) {
      const std::string args = internal::StrFormat(
          "--world frozenlake4x4 --lp-backend %s --l1 %.17g", backend.c_str(),
          l1);
      SCOPED_TRACE(args);
      const nlohmann::json json = RunJson("irl", args);
      ASSERT_FALSE(json.is_null());
      EXPECT_TRUE(json["expert_optimal"].get<bool>());
      if (l1 > 300) {
        EXPECT_EQ(json["nonzeros"].get<int>(), 0);
        EXPECT_NEAR(json["objective"].get<double>(), 0.0, 1e-9);
      }
    }
  }
}

// gamma near 0 leaves gamma P entries too small for the backends (left out);
// near 1 the bounds m <= 2 / (1 - gamma) dwarf |R| <= 1, which the LP layer's
// scaling must not push under the backends' tolerances.
TEST_F(LpMagnitudeTest, IrlAtExtremeGamma) {
  for (const std::string& backend : Backends()) {
    for (const char* extra : {"--gamma 1e-300", "--gamma 0.999999",
                              "--gamma 0.999999 --formulation sparse"}) {
      const std::string args =
          "--world frozenlake4x4 --lp-backend " + backend + " " + extra;
      SCOPED_TRACE(args);
      const nlohmann::json json = RunJson("irl", args);
      ASSERT_FALSE(json.is_null());
      EXPECT_TRUE(json["expert_optimal"].get<bool>());
    }
  }
}

}  // namespace
}  // namespace bellman
