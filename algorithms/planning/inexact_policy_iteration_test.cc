#include "bellman/algorithms/planning/inexact_policy_iteration.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/test_models.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using testing::MaxAbsDifference;

// The oracle: Howard's policy iteration on the dense view of the model, each
// evaluation by Gaussian elimination with partial pivoting, sharing no code
// with the library's solvers. An action replaces the current one only when
// better by 1e-12, far above the rounding of these small solves and far below
// the gaps between actions of the models here, so it ends at an optimal
// policy with its exact values.
class DenseReference {
 public:
  DenseReference(const Mdp& mdp, double gamma)
      : num_states_(mdp.num_states()),
        num_actions_(mdp.num_actions()),
        gamma_(gamma),
        transitions_(mdp.ToDense()) {
    for (int s = 0; s < num_states_; ++s) {
      terminal_.push_back(mdp.is_terminal(s));
      for (int a = 0; a < num_actions_; ++a) {
        rewards_.push_back(mdp.expected_reward(s, a));
      }
    }
  }

  std::vector<double> OptimalValues() const {
    std::vector<int> policy(num_states_, 0);
    for (;;) {
      const std::vector<double> v = Evaluate(policy);
      bool switched = false;
      for (int s = 0; s < num_states_; ++s) {
        for (int a = 0; a < num_actions_; ++a) {
          if (Q(v, s, a) > Q(v, s, policy[s]) + 1e-12) {
            policy[s] = a;
            switched = true;
          }
        }
      }
      if (!switched) return v;
    }
  }

 private:
  double Q(const std::vector<double>& v, int s, int a) const {
    if (terminal_[s]) return 0.0;
    double expected = 0.0;
    for (int next = 0; next < num_states_; ++next) {
      expected += transitions_(s, a, next) * v[next];
    }
    return rewards_[s * num_actions_ + a] + gamma_ * expected;
  }

  std::vector<double> Evaluate(const std::vector<int>& policy) const {
    const int n = num_states_;
    std::vector<std::vector<double>> m(n, std::vector<double>(n + 1, 0.0));
    for (int s = 0; s < n; ++s) {
      m[s][s] = 1.0;
      if (terminal_[s]) continue;  // V = 0: the dense view's self-loop aside
      for (int next = 0; next < n; ++next) {
        m[s][next] -= gamma_ * transitions_(s, policy[s], next);
      }
      m[s][n] = rewards_[s * num_actions_ + policy[s]];
    }
    for (int col = 0; col < n; ++col) {
      int pivot = col;
      for (int r = col + 1; r < n; ++r) {
        if (std::abs(m[r][col]) > std::abs(m[pivot][col])) pivot = r;
      }
      std::swap(m[col], m[pivot]);
      for (int r = col + 1; r < n; ++r) {
        const double factor = m[r][col] / m[col][col];
        if (factor == 0.0) continue;
        for (int c = col; c <= n; ++c) m[r][c] -= factor * m[col][c];
      }
    }
    std::vector<double> v(n);
    for (int r = n - 1; r >= 0; --r) {
      double sum = m[r][n];
      for (int c = r + 1; c < n; ++c) sum -= m[r][c] * v[c];
      v[r] = sum / m[r][r];
    }
    return v;
  }

  int num_states_;
  int num_actions_;
  double gamma_;
  DenseTransitions transitions_;
  std::vector<double> rewards_;  // r(s,a) at s * A + a
  std::vector<bool> terminal_;
};

// A chain of n states and two actions: "right" moves up with probability 0.6
// and down with 0.4; "stay" stays. The top state pays 1 per step and only
// stays, an absorbing set with value 1 / (1 - gamma); the bottom state pays
// -1 per step. At gamma = 0.999 I - gamma P_pi has a condition number in the
// thousands and the values span [-1000, 1000].
Mdp IllConditionedChain(int n) {
  MdpBuilder builder(n, 2);
  for (int s = 0; s < n; ++s) {
    const double reward = s == n - 1 ? 1.0 : s == 0 ? -1.0 : 0.0;
    builder.AddTransition(s, 1, s, 1.0, reward);
    if (s == n - 1) {
      builder.AddTransition(s, 0, s, 1.0, reward);
    } else {
      builder.AddTransition(s, 0, s + 1, 0.6, reward);
      builder.AddTransition(s, 0, std::max(s - 1, 0), 0.4, reward);
    }
  }
  return std::move(builder).Build();
}

// Terminal states and absorbing non-terminal cycles: from the 3 entry states
// every action leads into one of a terminal state (a payment on entering), a
// two-state cycle paying +0.5 and -0.2 in turn forever, or a self-loop paying
// -0.1 forever; a few states can move between entries first.
Mdp AbsorbingSets() {
  constexpr int kTerminal = 5, kCycleA = 6, kCycleB = 7, kSink = 8;
  MdpBuilder builder(9, 3);
  for (int s = 0; s < 5; ++s) {
    builder.AddTransition(s, 0, kTerminal, 0.7, 2.0);
    builder.AddTransition(s, 0, (s + 1) % 5, 0.3, -0.3);
    builder.AddTransition(s, 1, kCycleA, 0.5, 0.1 * s);
    builder.AddTransition(s, 1, kSink, 0.5, 0.0);
    builder.AddTransition(s, 2, (s + 2) % 5, 1.0, 0.05 * s);
  }
  builder.SetTerminal(kTerminal);
  for (int a = 0; a < 3; ++a) {
    builder.AddTransition(kCycleA, a, kCycleB, 1.0, 0.5);
    builder.AddTransition(kCycleB, a, kCycleA, 1.0, -0.2);
    builder.AddTransition(kSink, a, kSink, 1.0, -0.1);
  }
  return std::move(builder).Build();
}

// max_a r(s,a) + gamma sum_s' P(s'|s,a) v(s'), read from the model's CSR
// arrays as its header documents them (0 on terminal states, whose rows are
// empty).
double OptimalBackup(const Mdp& mdp, const std::vector<double>& v, double gamma,
                     int s) {
  const auto offsets = mdp.row_offsets();
  const auto states = mdp.next_states();
  const auto probabilities = mdp.probabilities();
  double best = -INFINITY;
  for (int a = 0; a < mdp.num_actions(); ++a) {
    const int64_t row = mdp.row(s, a);
    double expected = 0.0;
    for (int32_t k = offsets[row]; k < offsets[row + 1]; ++k) {
      expected += probabilities[k] * v[states[k]];
    }
    best = std::max(best, mdp.expected_reward(s, a) + gamma * expected);
  }
  return best;
}

PlanningOptions InexactOptions(double gamma, double tolerance) {
  PlanningOptions options;
  options.algorithm = PlanningAlgorithm::kInexactPolicyIteration;
  options.gamma = gamma;
  options.tolerance = tolerance;
  return options;
}

struct ReferenceCase {
  std::string name;
  Mdp (*build)();
  double gamma;
};

std::ostream& operator<<(std::ostream& os, const ReferenceCase& c) {
  return os << c.name;
}

class InexactReferenceTest : public ::testing::TestWithParam<ReferenceCase> {};

// The law: ||V - V*||_inf <= ||T V - V||_inf / (1 - gamma) for any V, so the
// answer lies within its reported bound of the oracle's V*; 1e-11 of slack
// covers the oracle's own rounding (its values reach 1e3 on the chain, where
// an ulp is 1e-13, times the elimination's growth). The residual is below the
// tolerance, as converged claims.
TEST_P(InexactReferenceTest, WithinItsCertifiedBoundOfTheExactValues) {
  const Mdp mdp = GetParam().build();
  PlanningOptions options = InexactOptions(GetParam().gamma, 1e-9);
  const PlanningResult result = Plan(mdp, options);
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_LT(result.summary.bellman_residual, options.tolerance);
  const std::vector<double> optimal =
      DenseReference(mdp, options.gamma).OptimalValues();
  EXPECT_LE(MaxAbsDifference(result.values, optimal),
            result.summary.value_error_bound + 1e-11);
  EXPECT_THAT(result.summary.message, HasSubstr("BiCGSTAB iteration"));
}

Mdp SmallRandom() { return testing::RandomMdp(40, 3, 3, 2, 11); }
Mdp WideRandom() { return testing::RandomMdp(120, 5, 6, 0, 12); }
Mdp Chain() { return IllConditionedChain(150); }

INSTANTIATE_TEST_SUITE_P(
    Models, InexactReferenceTest,
    ::testing::Values(ReferenceCase{"Random40", SmallRandom, 0.9},
                      ReferenceCase{"Random40Gamma099", SmallRandom, 0.99},
                      ReferenceCase{"Random120NoTerminal", WideRandom, 0.99},
                      ReferenceCase{"ChainGamma0999", Chain, 0.999},
                      ReferenceCase{"AbsorbingSets", AbsorbingSets, 0.99},
                      ReferenceCase{"AbsorbingSetsGamma0999", AbsorbingSets,
                                    0.999}),
    [](const ::testing::TestParamInfo<ReferenceCase>& info) {
      return info.param.name;
    });

// A medium model, beyond dense solves: 2304 states of a random lake, against
// a long value iteration written here. Its error after k sweeps from 0 is at
// most gamma^k ||V*||_inf; 3500 sweeps at 0.99 bring that to 5e-16 ||V*||,
// and ||V*|| <= 1 / (1 - gamma) = 100 here (rewards within [-1, 1]).
TEST(InexactPolicyIterationTest, LakeMatchesALongValueIteration) {
  const Mdp mdp = BuildFrozenLake(RandomLakeMap(48, 48, 0.1, 1));
  constexpr double kGamma = 0.99;
  const int S = mdp.num_states();
  std::vector<double> v(S, 0.0), next(S, 0.0);
  for (int sweep = 0; sweep < 3500; ++sweep) {
    for (int s = 0; s < S; ++s) next[s] = OptimalBackup(mdp, v, kGamma, s);
    v.swap(next);
  }
  PlanningOptions options = InexactOptions(kGamma, 1e-10);
  const PlanningResult result = Plan(mdp, options);
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_LE(MaxAbsDifference(result.values, v),
            result.summary.value_error_bound + 1e-12);
  EXPECT_LE(result.summary.value_error_bound, 1e-8);
}

// Every sum of the method is taken per fixed block of states in block order,
// so its answer on 1 and on 2 threads is the same to the last bit.
TEST(InexactPolicyIterationTest, SameAnswerOnOneAndTwoThreads) {
  const Mdp mdp = BuildFrozenLake(RandomLakeMap(48, 48, 0.1, 3));
  PlanningOptions options = InexactOptions(0.99, 1e-10);
  options.threads = 1;
  const PlanningResult one = Plan(mdp, options);
  options.threads = 2;
  const PlanningResult two = Plan(mdp, options);
  ASSERT_TRUE(one.summary.converged());
  EXPECT_EQ(one.values, two.values);
  EXPECT_EQ(one.policy, two.policy);
  EXPECT_EQ(one.summary.iterations, two.summary.iterations);
  EXPECT_EQ(one.summary.message, two.summary.message);
}

// epsilon stops at the first greedy step whose certified bound is within it,
// even with a tolerance that alone would run much longer.
TEST(InexactPolicyIterationTest, EpsilonStopsOnTheCertifiedBound) {
  const Mdp mdp = testing::RandomMdp(60, 4, 4, 3, 5);
  PlanningOptions options = InexactOptions(0.99, 1e-15);
  options.epsilon = 1e-4;
  const PlanningResult result = Plan(mdp, options);
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_LE(result.summary.value_error_bound, options.epsilon);
  const std::vector<double> optimal =
      DenseReference(mdp, options.gamma).OptimalValues();
  EXPECT_LE(MaxAbsDifference(result.values, optimal), options.epsilon);
  options.epsilon = 0.0;
  options.tolerance = 1e-13;
  EXPECT_GT(Plan(mdp, options).summary.iterations, result.summary.iterations);
}

// At the limit the answer is not converged, but finite, with the residual of
// the values returned (measured here independently of the summary).
TEST(InexactPolicyIterationTest, IterationLimitIsNotConvergence) {
  const Mdp mdp = BuildFrozenLake(RandomLakeMap(32, 32, 0.1, 2));
  PlanningOptions options = InexactOptions(0.99, 1e-12);
  options.max_iterations = 2;
  const PlanningResult result = Plan(mdp, options);
  EXPECT_EQ(result.summary.termination, Termination::kIterationLimit);
  EXPECT_EQ(result.summary.iterations, 2);
  EXPECT_THAT(result.summary.message, HasSubstr("NOT CONVERGED"));
  double residual = 0.0;
  for (int s = 0; s < mdp.num_states(); ++s) {
    residual = std::max(
        residual, std::abs(OptimalBackup(mdp, result.values, options.gamma, s) -
                           result.values[s]));
  }
  EXPECT_NEAR(result.summary.bellman_residual, residual, 1e-12);
  EXPECT_GT(residual, options.tolerance);
}

// At gamma = 1 the paying corridor's values, 1e308 a step, pass a double: a
// divergence, never a success.
TEST(InexactPolicyIterationTest, ValuesBeyondADoubleAreDivergence) {
  const Mdp mdp = testing::PayingCorridor(4, 1e308);
  const PlanningOptions options = InexactOptions(1.0, 1e-3);
  const PlanningResult result = Plan(mdp, options);
  EXPECT_EQ(result.summary.termination, Termination::kDiverged);
  EXPECT_FALSE(result.summary.answered());
  EXPECT_THAT(result.summary.message,
              HasSubstr("diverged: the values are not finite after"));
}

}  // namespace
}  // namespace bellman
