#include "bellman/algorithms/planning/average_reward.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/worlds/world_registry.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// The gain of a policy whose chain is irreducible, from its stationary
// distribution mu: mu (P - I) = 0 with sum mu = 1, one equation of the
// first replaced by the second, solved densely; gain = mu . r_pi.
double GainByStationaryDistribution(const Mdp& mdp,
                                    const DeterministicPolicy& policy) {
  const DenseTransitions t = mdp.ToDense();
  const int S = mdp.num_states();
  Eigen::MatrixXd system(S, S);
  Eigen::VectorXd right = Eigen::VectorXd::Zero(S);
  for (int s = 0; s < S; ++s) {
    for (int n = 0; n < S; ++n) {
      // Row n of (P - I)^T mu = 0.
      system(n, s) = t(s, policy[s], n) - (s == n ? 1.0 : 0.0);
    }
  }
  system.row(S - 1).setOnes();
  right(S - 1) = 1.0;
  const Eigen::VectorXd mu = system.fullPivLu().solve(right);
  double gain = 0.0;
  for (int s = 0; s < S; ++s) gain += mu(s) * mdp.expected_reward(s, policy[s]);
  return gain;
}

// Every policy's chain is irreducible and aperiodic: each (s, a) reaches
// every state.
Mdp FullSupport(int num_states, int num_actions, uint64_t seed) {
  return testing::RandomMdp(num_states, num_actions, num_states, 0, seed);
}

// The best gain of every deterministic policy of available actions (at most
// A^S of them), each from a dense linear solve that shares nothing with
// relative value iteration.
double BruteForceGain(const Mdp& mdp) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  int policies = 1;
  for (int s = 0; s < S; ++s) policies *= A;
  double best = -std::numeric_limits<double>::infinity();
  DeterministicPolicy policy(S);
  for (int code = 0; code < policies; ++code) {
    int digits = code;
    bool available = true;
    for (int s = 0; s < S; ++s, digits /= A) {
      policy[s] = digits % A;
      available = available && mdp.is_available(s, policy[s]);
    }
    if (!available) continue;
    best = std::max(best, GainByStationaryDistribution(mdp, policy));
  }
  return best;
}

class AverageRewardBruteForceTest : public ::testing::TestWithParam<double> {};

// The interval holds g* and the returned policy's gain, and is narrower than
// the tolerance; 1e-12 admits the dense solve's rounding. Also with action
// sets (the best action unavailable in about half the states), where the
// policy returned never takes an unavailable action.
TEST_P(AverageRewardBruteForceTest, IntervalHoldsTheBestGainOfEveryPolicy) {
  for (const uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    const Mdp mdp = seed <= 3 ? FullSupport(5, 3, seed)
                              : testing::RandomMaskedMdp(5, 3, 5, 0, seed);
    AverageRewardOptions options;
    options.tau = GetParam();
    options.tolerance = 1e-10;
    const AverageRewardResult result = SolveAverageReward(mdp, options);
    ASSERT_TRUE(result.summary.converged()) << result.summary.message;
    const double best = BruteForceGain(mdp);
    EXPECT_LE(result.gain_lower, best + 1e-12) << seed;
    EXPECT_GE(result.gain_upper, best - 1e-12) << seed;
    EXPECT_LT(result.gain_upper - result.gain_lower, options.tolerance);
    EXPECT_NEAR(result.average_reward, best, options.tolerance);
    EXPECT_GE(GainByStationaryDistribution(mdp, result.policy),
              result.gain_lower - 1e-12);
    EXPECT_EQ(result.bias[options.reference_state], 0.0);
    for (int s = 0; s < mdp.num_states(); ++s) {
      EXPECT_TRUE(mdp.is_available(s, result.policy[s])) << seed << " " << s;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Tau, AverageRewardBruteForceTest,
                         ::testing::Values(1.0, 0.5, 0.1));

// The bias solves the average-reward optimality equation of the model itself
// (not the transformed one): g + h(s) = max_a r(s,a) + (P h)(s,a), to within
// the interval's width over tau.
TEST(AverageRewardTest, BiasSolvesTheOptimalityEquation) {
  const Mdp mdp = FullSupport(6, 2, 4);
  AverageRewardOptions options;
  options.tolerance = 1e-11;
  const AverageRewardResult result = SolveAverageReward(mdp, options);
  ASSERT_TRUE(result.summary.converged());
  const DenseTransitions t = mdp.ToDense();
  for (int s = 0; s < 6; ++s) {
    double best = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < 2; ++a) {
      double q = mdp.expected_reward(s, a);
      for (int n = 0; n < 6; ++n) q += t(s, a, n) * result.bias[n];
      best = std::max(best, q);
    }
    EXPECT_NEAR(result.average_reward + result.bias[s], best,
                options.tolerance / options.tau)
        << s;
  }
}

// The Laurent expansion V*_gamma = g / (1 - gamma) + h + O(1 - gamma): (1 -
// gamma) V*_gamma tends to g in every state, with an error of (1 - gamma)
// times the bias, which is at most its span (the bias with P* h = 0 takes
// both signs). V*_gamma by policy iteration, exact evaluation.
TEST(AverageRewardTest, IsTheLimitOfTheScaledDiscountedValue) {
  const Mdp mdp = FullSupport(8, 3, 6);
  AverageRewardOptions options;
  options.tolerance = 1e-12;
  const AverageRewardResult result = SolveAverageReward(mdp, options);
  ASSERT_TRUE(result.summary.converged());
  const auto [lowest, highest] =
      std::minmax_element(result.bias.begin(), result.bias.end());
  const double span = *highest - *lowest;
  double previous_error = std::numeric_limits<double>::infinity();
  for (double gamma : {0.9, 0.99, 0.999}) {
    PlanningOptions discounted;
    discounted.algorithm = PlanningAlgorithm::kPolicyIteration;
    discounted.gamma = gamma;
    const std::vector<double> v = Plan(mdp, discounted).values;
    double error = 0.0;
    for (double value : v) {
      error = std::max(error,
                       std::abs((1.0 - gamma) * value - result.average_reward));
    }
    EXPECT_LE(error, (1.0 - gamma) * span * 1.5 + 1e-9) << gamma;
    EXPECT_LT(error, previous_error);
    previous_error = error;
  }
}

// pymdptoolbox's rules (tau 1, the last state as reference, its epsilon as
// the tolerance) on the example of its RelativeValueIteration documentation,
// P[a][s][s'] = {{{0.5, 0.5}, {0.8, 0.2}}, {{0, 1}, {0.1, 0.9}}} and R[s][a]
// = {{5, 10}, {-1, 2}}, whose published answer is average_reward
// 3.8852352464118312 (its lower end of the interval), policy (1, 0), 29
// iterations. The iterates differ from its own by constants alone, which
// neither the span nor min(T V - V) sees; 1e-12 admits the rounding.
TEST(AverageRewardTest, ReproducesThePublishedExampleOfPymdptoolbox) {
  const double p[2][2][2] = {{{0.5, 0.5}, {0.8, 0.2}},
                             {{0.0, 1.0}, {0.1, 0.9}}};
  const double r[2][2] = {{5.0, 10.0}, {-1.0, 2.0}};
  MdpBuilder builder(2, 2);
  for (int a = 0; a < 2; ++a) {
    for (int s = 0; s < 2; ++s) {
      for (int next = 0; next < 2; ++next) {
        if (p[a][s][next] > 0.0) {
          builder.AddTransition(s, a, next, p[a][s][next], r[s][a]);
        }
      }
    }
  }
  builder.SetStartState(0);
  const Mdp mdp = std::move(builder).Build();
  AverageRewardOptions options;
  options.tau = 1.0;
  options.reference_state = 1;
  options.tolerance = 0.01;
  const AverageRewardResult result = SolveAverageReward(mdp, options);
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_EQ(result.summary.iterations, 29);
  EXPECT_NEAR(result.gain_lower, 3.8852352464118312, 1e-12);
  EXPECT_EQ(result.policy, (DeterministicPolicy{1, 0}));
}

// 0 -> 1 paying 1, 1 -> 0 paying 0: gain 1/2, h(0) - h(1) = 1/2. The chain
// has period 2: without the transform the values swap forever, which the
// run reports as not converged, with an interval that still holds the gain.
Mdp TwoCycle() {
  MdpBuilder builder(2, 1);
  builder.AddTransition(0, 0, 1, 1.0, 1.0);
  builder.AddTransition(1, 0, 0, 1.0, 0.0);
  builder.SetStartState(0);
  return std::move(builder).Build();
}

TEST(AverageRewardTest, APeriodicModelConvergesOnlyWithTheTransform) {
  const Mdp mdp = TwoCycle();
  AverageRewardOptions options;
  options.tau = 1.0;
  options.max_iterations = 50;
  const AverageRewardResult periodic = SolveAverageReward(mdp, options);
  EXPECT_EQ(periodic.summary.termination, Termination::kIterationLimit);
  EXPECT_THAT(periodic.summary.message,
              HasSubstr("a periodic model never converges at tau 1"));
  EXPECT_LE(periodic.gain_lower, 0.5);
  EXPECT_GE(periodic.gain_upper, 0.5);

  options.tau = 0.5;
  options.tolerance = 1e-12;
  const AverageRewardResult transformed = SolveAverageReward(mdp, options);
  ASSERT_TRUE(transformed.summary.converged());
  EXPECT_NEAR(transformed.average_reward, 0.5, 1e-12);
  EXPECT_NEAR(transformed.bias[0] - transformed.bias[1], 0.5, 1e-11);
}

// Two states, each able to stay (paying 1 in state 0, 3 in state 1) or move
// to the other (paying 0), and a third, transient under every policy, that
// enters state 0. The model communicates on {0, 1} although staying in both
// is a policy with two closed classes: weakly communicating, accepted, and
// g* = 3 (move to state 1 and stay) in every state.
TEST(AverageRewardTest,
     AcceptsAWeaklyCommunicatingModelWithMultichainPolicies) {
  MdpBuilder builder(3, 2);
  builder.AddTransition(0, 0, 0, 1.0, 1.0);
  builder.AddTransition(0, 1, 1, 1.0, 0.0);
  builder.AddTransition(1, 0, 1, 1.0, 3.0);
  builder.AddTransition(1, 1, 0, 1.0, 0.0);
  for (int a = 0; a < 2; ++a) builder.AddTransition(2, a, 0, 1.0, 5.0);
  builder.SetStartState(2);
  const Mdp mdp = std::move(builder).Build();
  EXPECT_NO_THROW(CheckWeaklyCommunicating(mdp));
  AverageRewardOptions options;
  options.tolerance = 1e-12;
  const AverageRewardResult result = SolveAverageReward(mdp, options);
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_NEAR(result.average_reward, 3.0, 1e-12);
  EXPECT_EQ(result.policy[0], 1);
  EXPECT_EQ(result.policy[1], 0);
}

// From state 0 a policy chooses for ever between state 1 (paying 1 a step)
// and state 2 (paying 0): two closed sets, gains 1 and 0.
TEST(AverageRewardTest, RefusesAModelThatIsNotWeaklyCommunicating) {
  MdpBuilder builder(3, 2);
  for (int a = 0; a < 2; ++a) {
    builder.AddTransition(0, a, 1 + a, 1.0, 0.0);
    builder.AddTransition(1, a, 1, 1.0, 1.0);
    builder.AddTransition(2, a, 2, 1.0, 0.0);
  }
  builder.SetStartState(0);
  const Mdp mdp = std::move(builder).Build();
  try {
    SolveAverageReward(mdp, {});
    FAIL() << "no exception";
  } catch (const InvalidInput& error) {
    EXPECT_EQ(std::string(error.what()),
              "the average-reward criterion needs a weakly communicating "
              "model, and this one is not: a policy can stay forever among "
              "states that include s1, and another among states that include "
              "s2, and their gains need not be equal");
  }
}

// Solves `mdp`, on which every policy terminates, to `tolerance`, and checks
// the law for such a model: the gain is 0 in every state, so the interval
// holds 0 and its middle is 0 within the tolerance.
AverageRewardResult SolvedWithGainZero(const Mdp& mdp, double tolerance) {
  AverageRewardOptions options;
  options.tolerance = tolerance;
  const AverageRewardResult result = SolveAverageReward(mdp, options);
  EXPECT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_LE(result.gain_lower, 0.0);
  EXPECT_GE(result.gain_upper, 0.0);
  EXPECT_NEAR(result.average_reward, 0.0, tolerance);
  return result;
}

// Every policy ends in one of two terminal states: the gain is 0 everywhere,
// and the bias solves h(s) = r + P h with h(s1) = h(s2) (both are held at the
// same shifted value), so h(s0) - h(s1) = 0.5 * 1 + 0.5 * 3 = 2.
TEST(AverageRewardTest, AcceptsSeveralTerminalStatesWithGainZero) {
  MdpBuilder builder(3, 1);
  builder.AddTransition(0, 0, 1, 0.5, 1.0);
  builder.AddTransition(0, 0, 2, 0.5, 3.0);
  builder.SetTerminal(1);
  builder.SetTerminal(2);
  builder.SetStartState(0);
  const AverageRewardResult result =
      SolvedWithGainZero(std::move(builder).Build(), 1e-12);
  ASSERT_EQ(result.bias.size(), 3u);
  EXPECT_NEAR(result.bias[0] - result.bias[1], 2.0, 1e-9);
  EXPECT_NEAR(result.bias[1], result.bias[2], 1e-12);
}

// A model of terminal states only: nothing to choose, gain 0.
TEST(AverageRewardTest, AcceptsAModelOfTerminalStatesOnly) {
  MdpBuilder builder(2, 1);
  builder.SetTerminal(0);
  builder.SetTerminal(1);
  builder.SetStartState(0);
  const Mdp mdp = std::move(builder).Build();
  const AverageRewardResult result = SolveAverageReward(mdp, {});
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_EQ(result.gain_lower, 0.0);
  EXPECT_EQ(result.gain_upper, 0.0);
}

// On the course lake the goal is absorbing with gain 0, yet a policy can
// avoid it for ever (and collect the holes' -1): refused, naming the goal.
TEST(AverageRewardTest, RefusesTheLakeWhoseGoalCanBeAvoided) {
  const Mdp mdp = FindWorld("frozenlake4x4").Build();
  try {
    SolveAverageReward(mdp, {});
    FAIL() << "no exception";
  } catch (const InvalidInput& error) {
    EXPECT_THAT(error.what(), HasSubstr("(terminal, gain 0)"));
  }
}

// Where every policy ends in the one terminal state the gain is 0 in every
// state, and the model is accepted.
TEST(AverageRewardTest, AModelWhereEveryPolicyTerminatesHasGainZero) {
  SolvedWithGainZero(testing::Corridor(6), 1e-9);
}

TEST(AverageRewardTest, RefusesInvalidOptions) {
  const Mdp mdp = FullSupport(3, 2, 1);
  AverageRewardOptions options;
  options.tau = 0.0;
  EXPECT_THROW(SolveAverageReward(mdp, options), InvalidInput);
  options.tau = 1.5;
  EXPECT_THROW(SolveAverageReward(mdp, options), InvalidInput);
  options.tau = 0.5;
  options.reference_state = 3;
  try {
    SolveAverageReward(mdp, options);
    FAIL() << "no exception";
  } catch (const InvalidInput& error) {
    EXPECT_EQ(std::string(error.what()),
              "the reference state 3 is not a state (0 to 2)");
  }
}

// The registry's planner runs it with the planning options' settings, and
// its default transform is the library's.
TEST(AverageRewardTest, RegistryPlannerReturnsTheBiasAndTheInterval) {
  EXPECT_EQ(PlanningOptions().aperiodicity, AverageRewardOptions().tau);
  const Mdp mdp = FullSupport(5, 2, 8);
  PlanningOptions options;
  options.tolerance = 1e-10;
  const PlanningResult result = PlanRelativeValueIteration(mdp, options);
  ASSERT_TRUE(result.summary.converged());
  EXPECT_EQ(result.summary.algorithm, "relative-value-iteration");
  EXPECT_LE(result.gain_lower, BruteForceGain(mdp) + 1e-12);
  EXPECT_GE(result.gain_upper, BruteForceGain(mdp) - 1e-12);
  EXPECT_EQ(result.values.size(), 5u);
}

}  // namespace
}  // namespace bellman
