#include "bellman/algorithms/learning/simulation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

constexpr double kGamma = 0.9;

// State 0 and a terminal goal 1. Action 0 reaches the goal with 0.3 (paying
// 1) or stays (paying -0.2); action 1 reaches it with 0.6 (paying 0) or stays
// (paying 0.5). Under pi = (1/2, 1/2) an episode stays with q = 0.55 a step
// and expects r = 0.5 (0.3 - 0.14) + 0.5 (0.2) = 0.18 a step, so
// E[G over H steps] = r (1 - (gamma q)^H) / (1 - gamma q), V(0) = r / (1 -
// gamma q), and P(goal within H) = 1 - q^H.
Mdp TwoStates() {
  MdpBuilder builder(2, 2);
  builder.AddTransition(0, 0, 1, 0.3, 1.0);
  builder.AddTransition(0, 0, 0, 0.7, -0.2);
  builder.AddTransition(0, 1, 1, 0.6, 0.0);
  builder.AddTransition(0, 1, 0, 0.4, 0.5);
  builder.SetTerminal(1);
  return std::move(builder).Build();
}
constexpr double kStay = 0.55;
constexpr double kStepReward = 0.18;

const std::vector<uint8_t> kGoal = {0, 1};

TEST(SimulationTest, ExactReferencesMatchTheClosedForm) {
  const Mdp mdp = TwoStates();
  const StochasticPolicy uniform(2, 2);
  SimulationOptions options;
  options.max_steps = 7;
  options.episodes = 10;
  const SimulationResult result = SimulatePolicy(mdp, uniform, kGoal, options);
  const double gq = kGamma * kStay;
  EXPECT_NEAR(result.exact_value, kStepReward / (1.0 - gq), 1e-12);
  EXPECT_NEAR(result.exact_truncated_value,
              kStepReward * (1.0 - std::pow(gq, 7)) / (1.0 - gq), 1e-12);
  EXPECT_NEAR(result.exact_success_probability, 1.0 - std::pow(kStay, 7),
              1e-12);
  EXPECT_LE(std::abs(result.exact_value - result.exact_truncated_value),
            result.truncation_bound + 1e-15);
}

// A limit of 2^31 - 1 steps ends as soon as the mass still running is
// negligible (episodes here last 1 / (1 - q) ~ 2.2 steps), with the closed
// forms at H = infinity: E[G] = r / (1 - gamma q) and P(goal) = 1. Also at
// gamma = 1, where E[G] = r / (1 - q).
TEST(SimulationTest, AHugeStepLimitStopsOnceTheTailIsNegligible) {
  const Mdp mdp = TwoStates();
  const StochasticPolicy uniform(2, 2);
  for (const double gamma : {kGamma, 1.0}) {
    SCOPED_TRACE(gamma);
    SimulationOptions options;
    options.gamma = gamma;
    options.max_steps = 2147483647;
    options.episodes = 100;
    const SimulationResult result =
        SimulatePolicy(mdp, uniform, kGoal, options);
    const double gq = gamma * kStay;
    EXPECT_NEAR(result.exact_truncated_value, kStepReward / (1.0 - gq), 1e-14);
    EXPECT_NEAR(result.exact_success_probability, 1.0, 1e-15);
    EXPECT_EQ(result.truncated, 0);
  }
}

// A state pi never leaves, paying 1 a step, and a terminal goal it never
// reaches: every episode runs to the limit, and its return is
// (1 - gamma^H) / (1 - gamma), 10 to a double's precision at H = 2^31 - 1,
// though the walk stops after some 400 steps.
TEST(SimulationTest, AnEpisodeThatCannotEndStopsOnceItsDiscountIsNegligible) {
  MdpBuilder builder(2, 1);
  builder.AddTransition(0, 0, 0, 1.0, 1.0);
  builder.SetTerminal(1);
  builder.SetStartState(0);
  const Mdp mdp = std::move(builder).Build();
  SimulationOptions options;
  options.max_steps = 2147483647;
  options.episodes = 3;
  const SimulationResult result =
      SimulatePolicy(mdp, StochasticPolicy(2, 1), kGoal, options);
  EXPECT_NEAR(result.exact_truncated_value, 10.0, 1e-13);
  EXPECT_NEAR(result.mean_return.value, 10.0, 1e-13);
  EXPECT_EQ(result.exact_success_probability, 0.0);
  EXPECT_EQ(result.truncated, 3);
  EXPECT_EQ(result.successes, 0);
  EXPECT_EQ(result.mean_steps, 2147483647.0);
}

// The law behind the intervals: over independent seeds, a 95% interval holds
// the expectation it estimates in about 95% of runs. 400 seeds of 200
// episodes: the count of covering runs is Binomial(400, c) with c the true
// coverage; at c = 0.95 its standard deviation is 0.011, so [0.92, 0.98]
// fails with probability about 0.006 for an interval that is right (measured
// over 4000 seeds: 0.950 for the mean return, 0.948 for Wilson's). A wrong
// interval fails it: sigma instead of sigma / sqrt(n) covers every run, z = 1
// about 68% of them.
TEST(SimulationTest, IntervalsCoverTheirExpectationsAtTheConfidenceLevel) {
  const Mdp mdp = TwoStates();
  const StochasticPolicy uniform(2, 2);
  SimulationOptions options;
  options.episodes = 200;
  options.max_steps = 5;  // success is then not certain: 1 - 0.55^5 = 0.95
  int return_covered = 0;
  int success_covered = 0;
  constexpr int kSeeds = 400;
  for (int seed = 0; seed < kSeeds; ++seed) {
    options.seed = seed;
    const SimulationResult result =
        SimulatePolicy(mdp, uniform, kGoal, options);
    return_covered += result.mean_return.Contains(result.exact_truncated_value);
    success_covered +=
        result.success_rate.Contains(result.exact_success_probability);
  }
  EXPECT_GE(return_covered, 0.92 * kSeeds);
  EXPECT_LE(return_covered, 0.98 * kSeeds);
  EXPECT_GE(success_covered, 0.92 * kSeeds);
  EXPECT_LE(success_covered, 0.98 * kSeeds);
}

// On random models with rewards and stochastic policies of their own, every
// state's outcome drawn: the sampled mean is within 4.5 standard errors of
// E[G] (a false failure has probability about 7e-6 per model by the central
// limit theorem), and E[G] within the truncation bound of rho . V^pi.
TEST(SimulationTest, MeanReturnAgreesWithTheExactValueOnRandomModels) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const Mdp mdp = testing::RandomMdp(6, 3, 3, 1, seed);
    StochasticPolicy policy(6, 3);
    for (int s = 0; s < 6; ++s) {
      std::span<double> row = policy.mutable_row(s);
      row[0] = 0.6;
      row[1] = 0.3;
      row[2] = 0.1;
    }
    SimulationOptions options;
    options.episodes = 4000;
    options.max_steps = 40;
    options.seed = seed;
    std::vector<uint8_t> terminal(mdp.terminal_flags().begin(),
                                  mdp.terminal_flags().end());
    const SimulationResult result =
        SimulatePolicy(mdp, policy, terminal, options);
    const double standard_error =
        result.return_standard_deviation / std::sqrt(4000.0);
    EXPECT_NEAR(result.mean_return.value, result.exact_truncated_value,
                4.5 * standard_error)
        << "seed " << seed;
    EXPECT_NEAR(result.exact_truncated_value, result.exact_value,
                result.truncation_bound + 1e-12);
    const EvaluationResult exact = EvaluatePolicyExact(mdp, policy, kGamma);
    double rho_v = 0.0;
    for (int s = 0; s < 6; ++s) {
      rho_v += mdp.start_distribution()[s] * exact.values[s];
    }
    EXPECT_NEAR(result.exact_value, rho_v, 1e-12);
  }
}

TEST(SimulationTest, SameSeedSameResult) {
  const Mdp mdp = TwoStates();
  const StochasticPolicy uniform(2, 2);
  SimulationOptions options;
  options.seed = 42;
  const SimulationResult a = SimulatePolicy(mdp, uniform, kGoal, options);
  const SimulationResult b = SimulatePolicy(mdp, uniform, kGoal, options);
  EXPECT_EQ(a.mean_return.value, b.mean_return.value);
  EXPECT_EQ(a.successes, b.successes);
  options.seed = 43;
  EXPECT_NE(SimulatePolicy(mdp, uniform, kGoal, options).mean_return.value,
            a.mean_return.value);
}

TEST(SimulationTest, QuantilesAndWilson) {
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1e-12);
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-12);
  EXPECT_NEAR(NormalQuantile(0.05), -1.6448536269514722, 1e-12);
  // Wilson at 0 of 10, z = 1.96: [0, z^2 / (n + z^2)].
  const double z = 1.959963984540054;
  const Estimate none = WilsonInterval(0, 10, z);
  EXPECT_EQ(none.lower, 0.0);
  EXPECT_NEAR(none.upper, z * z / (10 + z * z), 1e-12);
}

TEST(SimulationTest, RefusesBadOptions) {
  const Mdp mdp = TwoStates();
  const StochasticPolicy uniform(2, 2);
  SimulationOptions options;
  options.episodes = 1;
  EXPECT_THROW(SimulatePolicy(mdp, uniform, kGoal, options), InvalidInput);
  options = {};
  options.confidence = 1.0;
  EXPECT_THROW(SimulatePolicy(mdp, uniform, kGoal, options), InvalidInput);
  options = {};
  EXPECT_THROW(SimulatePolicy(mdp, StochasticPolicy(3, 2), kGoal, options),
               InvalidInput);
  const std::vector<uint8_t> short_flags = {0};
  EXPECT_THROW(SimulatePolicy(mdp, uniform, short_flags, options),
               InvalidInput);
}

}  // namespace
}  // namespace bellman
