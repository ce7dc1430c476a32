#include "bellman/algorithms/planning/finite_horizon.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/test_models.h"
#include "bellman/worlds/world_registry.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using testing::MaxAbsDifference;

// V_0 of one Markov policy (a decision rule per stage) from the dense export,
// with no maximum anywhere: the brute force's evaluator.
std::vector<double> EvaluateStages(
    const Mdp& mdp, const DenseTransitions& t,
    const std::vector<DeterministicPolicy>& rules, double gamma,
    std::vector<double> v) {
  const int S = t.num_states();
  for (int stage = static_cast<int>(rules.size()) - 1; stage >= 0; --stage) {
    std::vector<double> earlier(S);
    for (int s = 0; s < S; ++s) {
      const int a = rules[stage][s];
      double q = mdp.expected_reward(s, a);
      for (int n = 0; n < S; ++n) q += gamma * t(s, a, n) * v[n];
      earlier[s] = q;
    }
    v = std::move(earlier);
  }
  return v;
}

// The best V_0 over every Markov deterministic policy of available actions,
// state by state: at most (A^S)^H of them. A finite-horizon optimum is
// attained by such a policy, in every state at once.
std::vector<double> BruteForceOptimum(const Mdp& mdp, int horizon, double gamma,
                                      const std::vector<double>& h) {
  const DenseTransitions t = mdp.ToDense();
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  int rules_per_stage = 1;
  for (int s = 0; s < S; ++s) rules_per_stage *= A;
  int64_t policies = 1;
  for (int stage = 0; stage < horizon; ++stage) policies *= rules_per_stage;
  std::vector<double> best(S, -std::numeric_limits<double>::infinity());
  std::vector<DeterministicPolicy> rules(horizon, DeterministicPolicy(S));
  for (int64_t code = 0; code < policies; ++code) {
    int64_t digits = code;
    bool available = true;
    for (int stage = 0; stage < horizon; ++stage) {
      for (int s = 0; s < S; ++s) {
        rules[stage][s] = static_cast<int>(digits % A);
        available = available && mdp.is_available(s, rules[stage][s]);
        digits /= A;
      }
    }
    if (!available) continue;
    const std::vector<double> v = EvaluateStages(mdp, t, rules, gamma, h);
    for (int s = 0; s < S; ++s) best[s] = std::max(best[s], v[s]);
  }
  return best;
}

struct TinyCase {
  const char* name;
  int num_states;
  int num_terminal;
  int horizon;
  double gamma;
  // Action sets: the model's best action unavailable in some states.
  bool masked = false;
};

class FiniteHorizonBruteForceTest : public ::testing::TestWithParam<TinyCase> {
};

// Every stage's values against the brute force over the policies of the
// remaining stages, with terminal values; the returned rules, evaluated with
// no maximum, give V_0 again. 1e-12: sums of a few terms of order 1.
TEST_P(FiniteHorizonBruteForceTest, MatchesTheBestOfEveryPolicy) {
  const TinyCase& tiny = GetParam();
  const Mdp mdp = tiny.masked ? testing::RandomMaskedMdp(tiny.num_states, 2, 2,
                                                         tiny.num_terminal, 7)
                              : testing::RandomMdp(tiny.num_states, 2, 2,
                                                   tiny.num_terminal, 7);
  FiniteHorizonOptions options;
  options.horizon = tiny.horizon;
  options.gamma = tiny.gamma;
  options.terminal_values.assign(tiny.num_states, 0.0);
  for (int s = 0; s < tiny.num_states - tiny.num_terminal; ++s) {
    options.terminal_values[s] = 0.5 * s - 0.7;
  }
  const FiniteHorizonResult result = SolveFiniteHorizon(mdp, options);
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_EQ(result.summary.iterations, tiny.horizon);
  ASSERT_EQ(result.stage_values.size(), static_cast<size_t>(tiny.horizon + 1));
  ASSERT_EQ(result.stage_policies.size(), static_cast<size_t>(tiny.horizon));
  EXPECT_EQ(result.stage_values.back(), options.terminal_values);
  for (int t = 0; t < tiny.horizon; ++t) {
    EXPECT_LE(
        MaxAbsDifference(result.stage_values[t],
                         BruteForceOptimum(mdp, tiny.horizon - t, tiny.gamma,
                                           options.terminal_values)),
        1e-12)
        << "stage " << t;
  }
  EXPECT_LE(
      MaxAbsDifference(EvaluateStages(mdp, mdp.ToDense(), result.stage_policies,
                                      tiny.gamma, options.terminal_values),
                       result.stage_values[0]),
      1e-12);
  for (const DeterministicPolicy& rule : result.stage_policies) {
    for (int s = 0; s < tiny.num_states; ++s) {
      EXPECT_TRUE(mdp.is_available(s, rule[s])) << "state " << s;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Tiny, FiniteHorizonBruteForceTest,
    ::testing::Values(TinyCase{"Undiscounted", 3, 0, 3, 1.0},
                      TinyCase{"Discounted", 3, 0, 3, 0.8},
                      TinyCase{"WithATerminalState", 4, 1, 2, 1.0},
                      TinyCase{"WithActionSets", 4, 1, 3, 0.9, true}),
    [](const auto& info) { return std::string(info.param.name); });

// pymdptoolbox's FiniteHorizon documentation solves its forest example (3
// states; wait: stay young with 0.1 fire back to state 0, else grow, paying
// 4 in the oldest state; cut: back to state 0 paying 0, 1, 2) at gamma 0.9
// over 3 periods and prints V (to 4 decimals) and the policy by stage; the
// tie of state 0 with one step to go (both actions pay 0) goes to action 0
// there as here.
TEST(FiniteHorizonTest, ReproducesThePublishedForestExampleOfPymdptoolbox) {
  MdpBuilder builder(3, 2);
  const double wait_reward[3] = {0.0, 0.0, 4.0};
  const double cut_reward[3] = {0.0, 1.0, 2.0};
  for (int s = 0; s < 3; ++s) {
    builder.AddTransition(s, 0, 0, 0.1, wait_reward[s]);
    builder.AddTransition(s, 0, std::min(s + 1, 2), 0.9, wait_reward[s]);
    builder.AddTransition(s, 1, 0, 1.0, cut_reward[s]);
  }
  builder.SetStartState(0);
  const Mdp mdp = std::move(builder).Build();
  FiniteHorizonOptions options;
  options.horizon = 3;
  options.gamma = 0.9;
  const FiniteHorizonResult result = SolveFiniteHorizon(mdp, options);
  const double published[3][4] = {{2.6973, 0.81, 0.0, 0.0},
                                  {5.9373, 3.24, 1.0, 0.0},
                                  {9.9373, 7.24, 4.0, 0.0}};
  const int published_policy[3][3] = {{0, 0, 0}, {0, 0, 1}, {0, 0, 0}};
  for (int s = 0; s < 3; ++s) {
    for (int t = 0; t <= 3; ++t) {
      EXPECT_NEAR(result.stage_values[t][s], published[s][t], 5e-5)
          << s << " " << t;
    }
    for (int t = 0; t < 3; ++t) {
      EXPECT_EQ(result.stage_policies[t][s], published_policy[s][t])
          << s << " " << t;
    }
  }
}

// With h = 0, V_0 is value iteration's H-th sweep from V = 0 (a second
// algorithm, which stops at its iteration limit H here).
TEST(FiniteHorizonTest, IsValueIterationsHthIterate) {
  const Mdp mdp = FindWorld("frozenlake8x8").Build();
  for (int horizon : {1, 7, 40}) {
    FiniteHorizonOptions options;
    options.horizon = horizon;
    options.gamma = 0.9;
    const FiniteHorizonResult result = SolveFiniteHorizon(mdp, options);
    PlanningOptions sweeps;
    sweeps.gamma = 0.9;
    sweeps.tolerance = std::numeric_limits<double>::min();
    sweeps.max_iterations = horizon;
    const PlanningResult iterate = Plan(mdp, sweeps);
    EXPECT_EQ(iterate.summary.iterations, horizon);
    EXPECT_LE(MaxAbsDifference(result.stage_values[0], iterate.values), 1e-14)
        << horizon;
  }
}

// The contraction law: with h = 0, ||V_0 - V*|| <= gamma^H ||V*||, V* from
// policy iteration (exact evaluation); 1e-9 covers its linear solve.
TEST(FiniteHorizonTest, DiscountedStagesApproachVStar) {
  const Mdp mdp = testing::RandomMdp(30, 3, 4, 2, 5);
  PlanningOptions exact;
  exact.algorithm = PlanningAlgorithm::kPolicyIteration;
  exact.gamma = 0.9;
  const std::vector<double> v_star = Plan(mdp, exact).values;
  const double size = MaxAbsDifference(v_star, std::vector<double>(30, 0.0));
  double previous_error = std::numeric_limits<double>::infinity();
  for (int horizon : {5, 20, 80, 200}) {
    FiniteHorizonOptions options;
    options.horizon = horizon;
    options.gamma = 0.9;
    const double error = MaxAbsDifference(
        SolveFiniteHorizon(mdp, options).stage_values[0], v_star);
    EXPECT_LE(error, std::pow(0.9, horizon) * size + 1e-9) << horizon;
    EXPECT_LE(error, previous_error);
    previous_error = error;
  }
  EXPECT_LT(previous_error, 1e-8);
}

TEST(FiniteHorizonTest, RefusesWhatItCannotPlan) {
  const Mdp mdp = testing::RandomMdp(4, 2, 2, 1, 3);
  auto refusal = [&](FiniteHorizonOptions options) {
    try {
      SolveFiniteHorizon(mdp, options);
    } catch (const InvalidInput& error) {
      return std::string(error.what());
    }
    return std::string("no exception");
  };
  FiniteHorizonOptions options;
  options.horizon = 0;
  EXPECT_EQ(refusal(options), "the horizon must be at least 1, got 0");
  options.horizon = 3;
  options.gamma = 1.5;
  EXPECT_THAT(refusal(options), HasSubstr("gamma must be in [0, 1]"));
  options.gamma = 1.0;
  options.terminal_values = {1.0, 2.0};
  EXPECT_EQ(refusal(options),
            "the terminal values have 2 entries, expected one per state (4)");
  options.terminal_values = {0.0, std::nan(""), 0.0, 0.0};
  EXPECT_THAT(refusal(options),
              HasSubstr("the terminal value of state s1 is nan"));
  options.terminal_values = {0.0, 0.0, 0.0, 1.0};
  EXPECT_EQ(refusal(options),
            "the terminal value of state s3 is 1, but it is a terminal "
            "state, whose value is 0");
  options.terminal_values.clear();
  options.horizon = 50'000'000;
  EXPECT_THAT(refusal(options), HasSubstr("stage values, more than the"));
}

// The registry's planner: stage 0 as values and policy, the stages beside,
// and no horizon refused rather than guessed.
TEST(FiniteHorizonTest, RegistryPlannerReturnsStageZero) {
  const Mdp mdp = testing::RandomMdp(6, 2, 3, 1, 9);
  PlanningOptions options;
  EXPECT_THROW(PlanFiniteHorizon(mdp, options), InvalidInput);
  options.horizon = 4;
  options.gamma = 1.0;
  const PlanningResult result = PlanFiniteHorizon(mdp, options);
  ASSERT_EQ(result.stage_values.size(), 5u);
  EXPECT_EQ(result.values, result.stage_values[0]);
  EXPECT_EQ(result.policy, result.stage_policies[0]);
  EXPECT_EQ(result.summary.algorithm, "finite-horizon");
}

}  // namespace
}  // namespace bellman
