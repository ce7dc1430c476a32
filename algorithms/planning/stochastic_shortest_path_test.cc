// gamma = 1 on stochastic shortest paths: the planners that take it against
// a brute force over deterministic policies, and against the published
// utilities of Russell & Norvig's 4x3 world.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/brute_force.h"
#include "bellman/worlds/russell_norvig.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// V^pi at gamma = 1 by Gaussian elimination with partial pivoting on the
// dense (I - P_pi) V = r_pi (terminal rows: V = 0), sharing no code with
// the evaluators. Empty when pi does not reach a terminal state from every
// state (found by reachability in P_pi's support, which also makes the
// system singular).
std::vector<double> ProperPolicyValues(const Mdp& mdp,
                                       const std::vector<int>& policy) {
  const int S = mdp.num_states();
  const std::vector<bool> reaches = testing::ReachesTermination(mdp, policy);
  if (std::count(reaches.begin(), reaches.end(), false) > 0) return {};
  std::vector<std::vector<double>> m(S, std::vector<double>(S + 1, 0.0));
  for (int s = 0; s < S; ++s) {
    m[s][s] = 1.0;
    if (mdp.is_terminal(s)) continue;
    const int64_t r = mdp.row(s, policy[s]);
    for (int32_t k = mdp.row_offsets()[r]; k < mdp.row_offsets()[r + 1]; ++k) {
      m[s][mdp.next_states()[k]] -= mdp.probabilities()[k];
      m[s][S] += mdp.probabilities()[k] * mdp.rewards()[k];
    }
  }
  for (int c = 0; c < S; ++c) {
    int pivot = c;
    for (int i = c + 1; i < S; ++i) {
      if (std::abs(m[i][c]) > std::abs(m[pivot][c])) pivot = i;
    }
    std::swap(m[c], m[pivot]);
    for (int i = 0; i < S; ++i) {
      if (i == c) continue;
      const double factor = m[i][c] / m[c][c];
      for (int j = c; j <= S; ++j) m[i][j] -= factor * m[c][j];
    }
  }
  std::vector<double> v(S);
  for (int s = 0; s < S; ++s) v[s] = m[s][S] / m[s][s];
  return v;
}

// V* of a stochastic shortest path: the best proper deterministic policy's
// values, state by state (one policy attains them all, Bertsekas &
// Tsitsiklis 1991, Prop. 2), improper ones losing without bound.
std::vector<double> BruteForceOptimum(const Mdp& mdp) {
  std::vector<double> best(mdp.num_states(), -INFINITY);
  testing::ForEachDeterministicPolicy(mdp, [&](const std::vector<int>& policy) {
    const std::vector<double> v = ProperPolicyValues(mdp, policy);
    for (int s = 0; s < static_cast<int>(v.size()); ++s) {
      best[s] = std::max(best[s], v[s]);
    }
  });
  return best;
}

// A random stochastic shortest path: 6 states, the last terminal, 3
// actions; each (s, a) reaches 1 to 3 states (itself possibly, so loops are
// common) with random weights, and pays a reward uniform in [-2, -0.1] on
// each outcome, plus up to +3 on arriving at the terminal state, so that
// the best routes trade steps against the prize. Every action loses, so
// condition (b) of CheckStochasticShortestPath holds; (a) may not.
Mdp RandomShortestPath(uint64_t seed) {
  constexpr int S = 6, A = 3;
  Rng rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  MdpBuilder builder(S, A);
  for (int s = 0; s + 1 < S; ++s) {
    for (int a = 0; a < A; ++a) {
      const int branching = 1 + static_cast<int>(unit(rng) * 3);
      std::vector<int> next;
      while (static_cast<int>(next.size()) < branching) {
        const int t = static_cast<int>(unit(rng) * S) % S;
        if (std::find(next.begin(), next.end(), t) == next.end()) {
          next.push_back(t);
        }
      }
      std::vector<double> weights;
      double total = 0.0;
      for (size_t k = 0; k < next.size(); ++k) {
        weights.push_back(0.1 + unit(rng));
        total += weights.back();
      }
      for (size_t k = 0; k < next.size(); ++k) {
        const double prize = next[k] == S - 1 ? 3.0 * unit(rng) : 0.0;
        builder.AddTransition(s, a, next[k], weights[k] / total,
                              -0.1 - 1.9 * unit(rng) + prize);
      }
    }
  }
  builder.SetTerminal(S - 1);
  return std::move(builder).Build();
}

// `algorithm` at gamma = 1 to a change or residual of 1e-12.
PlanningResult PlanAtGammaOne(const Mdp& mdp, PlanningAlgorithm algorithm) {
  PlanningOptions options;
  options.algorithm = algorithm;
  options.gamma = 1.0;
  options.tolerance = 1e-12;
  options.max_iterations = 1000000;
  return Plan(mdp, options);
}

// Each planner that takes gamma = 1 finds V* of the brute force: to 1e-6,
// where value iteration's tolerance of 1e-12 on the change leaves an error
// of the change times the expected steps to termination (below 1e4 here,
// every step ending with probability >= about 0.05 from some state: far
// below 1e-6), and policy iteration is exact up to rounding.
TEST(StochasticShortestPathTest, PlannersFindTheBruteForceOptimum) {
  int solved = 0;
  for (uint64_t seed = 0; seed < 60; ++seed) {
    const Mdp mdp = RandomShortestPath(seed);
    const std::vector<double> expected = BruteForceOptimum(mdp);
    if (std::any_of(expected.begin(), expected.end(),
                    [](double v) { return std::isinf(v); })) {
      // No policy terminates from some state: condition (a) fails.
      EXPECT_THROW(CheckDiscount(mdp, 1.0), InvalidInput) << "seed " << seed;
      continue;
    }
    ++solved;
    for (const PlanningAlgorithm algorithm :
         {PlanningAlgorithm::kValueIteration, PlanningAlgorithm::kGaussSeidel,
          PlanningAlgorithm::kPolicyIteration}) {
      const PlanningResult result = PlanAtGammaOne(mdp, algorithm);
      ASSERT_TRUE(result.summary.converged())
          << "seed " << seed << " " << result.summary.message;
      for (int s = 0; s < mdp.num_states(); ++s) {
        EXPECT_NEAR(result.values[s], expected[s], 1e-6)
            << "seed " << seed << " state " << s << " "
            << PlanningAlgorithmName(algorithm);
      }
      // The policy returned is proper and worth V*.
      const std::vector<double> achieved =
          ProperPolicyValues(mdp, result.policy);
      ASSERT_EQ(achieved.size(), expected.size()) << "seed " << seed;
      for (int s = 0; s < mdp.num_states(); ++s) {
        EXPECT_NEAR(achieved[s], expected[s], 1e-6) << "seed " << seed;
      }
      // No bound is claimed at gamma = 1 (planning.h).
      EXPECT_TRUE(std::isnan(result.summary.value_error_bound));
    }
  }
  // Most draws have a proper policy (each action reaches up to 3 states);
  // mdp/analysis_test.cc tests the refusals against their own brute force.
  EXPECT_GE(solved, 50);
}

// Russell & Norvig, AIMA (3rd ed.), Figure 17.3: the utilities of the 4x3
// world at gamma = 1 and R = -0.04, printed to 3 decimals, so within 0.0005
// of the exact values (value iteration to a change of 1e-12 adds less than
// 1e-9: each step ends with probability >= 0.1 within 6 steps).
TEST(StochasticShortestPathTest, RussellNorvigUtilitiesAreTheBooks) {
  const Mdp mdp = BuildRussellNorvig4x3();
  const struct {
    const char* state;
    double utility;
  } kFigure17_3[] = {{"(1,3)", 0.812}, {"(2,3)", 0.868}, {"(3,3)", 0.918},
                     {"(1,2)", 0.762}, {"(3,2)", 0.660}, {"(1,1)", 0.705},
                     {"(2,1)", 0.655}, {"(3,1)", 0.611}, {"(4,1)", 0.388}};
  for (const PlanningAlgorithm algorithm :
       {PlanningAlgorithm::kValueIteration, PlanningAlgorithm::kGaussSeidel,
        PlanningAlgorithm::kPolicyIteration}) {
    const PlanningResult result = PlanAtGammaOne(mdp, algorithm);
    ASSERT_TRUE(result.summary.converged()) << result.summary.message;
    for (const auto& [state, utility] : kFigure17_3) {
      int s = 0;
      while (mdp.state_name(s) != state) ++s;
      EXPECT_NEAR(result.values[s], utility, 0.0005)
          << state << " " << PlanningAlgorithmName(algorithm);
    }
  }
}

// Figure 17.2 (a): the optimal policy at R = -0.04, drawn as arrows
// (0 left, 1 down, 2 right, 3 up), rows from the top, '.' for the wall and
// the two terminal squares.
TEST(StochasticShortestPathTest, RussellNorvigPolicyIsTheBooks) {
  const Mdp mdp = BuildRussellNorvig4x3();
  const PlanningResult result =
      PlanAtGammaOne(mdp, PlanningAlgorithm::kValueIteration);
  const char kFigure17_2[] =
      ">>>."
      "^.^."
      "^<<<";
  const char kArrows[] = "<v>^";
  std::string drawn;
  for (int s = 0; s < mdp.num_states(); ++s) {
    drawn += mdp.is_terminal(s) ? '.' : kArrows[result.policy[s]];
  }
  EXPECT_EQ(drawn, kFigure17_2);
}

// Policy iteration starts from a proper policy where action 0 everywhere is
// not one (in the 4x3 world "left" everywhere never leaves the left three
// columns), and refuses an improper initial policy it is given.
TEST(StochasticShortestPathTest, PolicyIterationNeedsAProperStart) {
  const Mdp mdp = BuildRussellNorvig4x3();
  ASSERT_FALSE(PolicyTerminates(mdp, [](int, int a) { return a == 0; }));
  PlanningOptions options;
  options.algorithm = PlanningAlgorithm::kPolicyIteration;
  options.gamma = 1.0;
  EXPECT_TRUE(Plan(mdp, options).summary.converged());
  options.initial_policy.assign(mdp.num_states(), 0);
  EXPECT_THAT(
      [&] { Plan(mdp, options); },
      ::testing::ThrowsMessage<InvalidInput>(HasSubstr(
          "gamma = 1 needs the policy to reach a terminal state from every "
          "state, but from 8 states (first: (1,3)) it never does")));
}

// Modified and inexact policy iteration take gamma = 1 only where every
// policy terminates: the 4x3 world has policies that bump into walls for
// ever.
TEST(StochasticShortestPathTest, PartialEvaluationsRefuseImproperPolicies) {
  const Mdp mdp = BuildRussellNorvig4x3();
  for (const PlanningAlgorithm algorithm :
       {PlanningAlgorithm::kModifiedPolicyIteration,
        PlanningAlgorithm::kInexactPolicyIteration}) {
    PlanningOptions options;
    options.algorithm = algorithm;
    options.gamma = 1.0;
    EXPECT_THAT([&] { Plan(mdp, options); },
                ::testing::ThrowsMessage<InvalidInput>(
                    HasSubstr(std::string(PlanningAlgorithmName(algorithm)) +
                              " at gamma = 1 needs every policy to reach a "
                              "terminal state")));
  }
}

}  // namespace
}  // namespace bellman
