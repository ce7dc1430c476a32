#include "bellman/algorithms/planning/policy_evaluation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/mdp/policy.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/test_models.h"
#include "bellman/worlds/frozen_lake.h"
#include "bellman/worlds/world_registry.h"

namespace bellman {
namespace {

using testing::MaxAbsDifference;
using testing::NamedModel;

using ::testing::HasSubstr;

constexpr double kGamma = 0.9;

// Solves A x = b by Gaussian elimination with partial pivoting: the oracle,
// written without the library's (or Eigen's) sparse machinery.
std::vector<double> GaussianSolve(std::vector<std::vector<double>> a,
                                  std::vector<double> b) {
  const int n = static_cast<int>(b.size());
  for (int col = 0; col < n; ++col) {
    int pivot = col;
    for (int r = col + 1; r < n; ++r) {
      if (std::abs(a[r][col]) > std::abs(a[pivot][col])) pivot = r;
    }
    std::swap(a[col], a[pivot]);
    std::swap(b[col], b[pivot]);
    for (int r = col + 1; r < n; ++r) {
      const double factor = a[r][col] / a[col][col];
      if (factor == 0.0) continue;
      for (int c = col; c < n; ++c) a[r][c] -= factor * a[col][c];
      b[r] -= factor * b[col];
    }
  }
  std::vector<double> x(n);
  for (int r = n - 1; r >= 0; --r) {
    double sum = b[r];
    for (int c = r + 1; c < n; ++c) sum -= a[r][c] * x[c];
    x[r] = sum / a[r][r];
  }
  return x;
}

// P_pi and r_pi from the dense export and r(s,a): row s of P_pi is
// sum_a pi(a|s) T[s][a][.]. A terminal state has value 0 by definition (the
// dense view shows it as a self-loop, which at gamma = 1 would make I - P_pi
// singular), so its row of the system is the identity row with right-hand side
// 0.
struct DensePolicyModel {
  std::vector<std::vector<double>> p_pi;  // S x S
  std::vector<double> r_pi;
  std::vector<bool> terminal;

  DensePolicyModel(const Mdp& mdp, const StochasticPolicy& policy) {
    const int S = mdp.num_states();
    const DenseTransitions t = mdp.ToDense();
    p_pi.assign(S, std::vector<double>(S, 0.0));
    r_pi.assign(S, 0.0);
    terminal.assign(S, false);
    for (int s = 0; s < S; ++s) {
      terminal[s] = mdp.is_terminal(s);
      if (terminal[s]) continue;
      for (int a = 0; a < mdp.num_actions(); ++a) {
        const double w = policy.probability(s, a);
        r_pi[s] += w * mdp.expected_reward(s, a);
        for (int next = 0; next < S; ++next) p_pi[s][next] += w * t(s, a, next);
      }
    }
  }

  std::vector<double> Solve(double gamma) const {
    const int S = static_cast<int>(r_pi.size());
    std::vector<std::vector<double>> a(S, std::vector<double>(S, 0.0));
    for (int s = 0; s < S; ++s) {
      a[s][s] = 1.0;
      if (terminal[s]) continue;
      for (int next = 0; next < S; ++next) a[s][next] -= gamma * p_pi[s][next];
    }
    std::vector<double> b = r_pi;
    for (int s = 0; s < S; ++s) {
      if (terminal[s]) b[s] = 0.0;
    }
    return GaussianSolve(a, b);
  }

  // ||r_pi + gamma P_pi V - V||_inf over non-terminal states, and |V| on
  // terminal.
  double BellmanResidual(const std::vector<double>& v, double gamma) const {
    double residual = 0.0;
    for (size_t s = 0; s < v.size(); ++s) {
      double backup = 0.0;
      if (!terminal[s]) {
        double expected_next = 0.0;
        for (size_t next = 0; next < v.size(); ++next) {
          expected_next += p_pi[s][next] * v[next];
        }
        backup = r_pi[s] + gamma * expected_next;
      }
      residual = std::max(residual, std::abs(backup - v[s]));
    }
    return residual;
  }
};

DeterministicPolicy RandomDeterministicPolicy(const Mdp& mdp, uint64_t seed) {
  Rng rng(seed);
  DeterministicPolicy policy(mdp.num_states());
  for (int& a : policy)
    a = static_cast<int>(UniformIndex(rng, mdp.num_actions()));
  return policy;
}

// Random weights with about a third of the actions given weight 0 (but never
// all).
StochasticPolicy RandomStochasticPolicy(const Mdp& mdp, uint64_t seed) {
  Rng rng(seed);
  StochasticPolicy policy(mdp.num_states(), mdp.num_actions());
  for (int s = 0; s < mdp.num_states(); ++s) {
    std::span<double> row = policy.mutable_row(s);
    double total = 0.0;
    for (double& w : row) {
      w = UniformDouble(rng) < 0.33 ? 0.0 : UniformDouble(rng);
      total += w;
    }
    if (total == 0.0) {
      row[0] = 1.0;
      total = 1.0;
    }
    for (double& w : row) w /= total;
  }
  return policy;
}

std::vector<NamedModel> EvaluationModels() {
  std::vector<NamedModel> models = testing::WorldModels();
  for (uint64_t seed : {4, 5}) {
    models.push_back({"random50_seed" + std::to_string(seed), [seed] {
                        return testing::RandomMdp(50, 4, 6, 4, seed);
                      }});
  }
  models.push_back({"random25_no_terminals",
                    [] { return testing::RandomMdp(25, 3, 5, 0, 8); }});
  return models;
}

// How the exact solution is computed: sparse LU on a deterministic or a
// stochastic policy, or BiCGSTAB on a deterministic one, from 0 or from a rough
// guess.
enum class ExactMethod {
  kLuDeterministic,
  kLuStochastic,
  kKrylovFromZero,
  kKrylovFromGuess
};

std::string ExactMethodName(ExactMethod method) {
  switch (method) {
    case ExactMethod::kLuDeterministic:
      return "LuDeterministic";
    case ExactMethod::kLuStochastic:
      return "LuStochastic";
    case ExactMethod::kKrylovFromZero:
      return "KrylovFromZero";
    case ExactMethod::kKrylovFromGuess:
      return "KrylovFromGuess";
  }
  return "Unknown";
}

class ExactEvaluationTest
    : public ::testing::TestWithParam<std::tuple<NamedModel, ExactMethod>> {};

// Against the dense Gaussian elimination, on random deterministic and
// stochastic policies. ||(I - gamma P_pi)^-1||_inf <= 1/(1 - gamma) = 10, so
// LU's error is at most about S * eps * 10 * max|V| ~ 64 * 1.1e-16 * 10 * 10 =
// 7e-12; BiCGSTAB stops at a relative 2-norm residual of 1e-14, i.e. ||r||_inf
// <= 1e-14 sqrt(S) max|r_pi| < 1e-13, an error below 1e-12. 1e-10 is safe for
// both, and far below the effect of any wrong coefficient.
TEST_P(ExactEvaluationTest, MatchesDenseSolveAndSatisfiesTheBellmanEquation) {
  const auto& [model, method] = GetParam();
  const Mdp mdp = model.build();
  EvaluationResult result;
  StochasticPolicy weights(mdp.num_states(), mdp.num_actions());
  if (method == ExactMethod::kLuStochastic) {
    weights = RandomStochasticPolicy(mdp, 32);
    result = EvaluatePolicyExact(mdp, weights, kGamma);
  } else {
    const DeterministicPolicy policy = RandomDeterministicPolicy(mdp, 31);
    weights = StochasticPolicy::FromDeterministic(policy, mdp.num_actions());
    if (method == ExactMethod::kLuDeterministic) {
      result = EvaluatePolicyExact(mdp, policy, kGamma);
    } else {
      std::vector<double> guess;  // empty: from 0
      if (method == ExactMethod::kKrylovFromGuess) {
        guess.assign(mdp.num_states(), 0.0);
        for (int s = 0; s < mdp.num_states(); ++s) guess[s] = std::cos(s);
      }
      result = EvaluatePolicyKrylov(mdp, policy, kGamma, guess);
      EXPECT_EQ(result.summary.algorithm, "krylov-evaluation");
    }
  }
  const DensePolicyModel dense(mdp, weights);
  EXPECT_LE(MaxAbsDifference(result.values, dense.Solve(kGamma)), 1e-10);
  // V = r_pi + gamma P_pi V at the solution, to rounding (|V| <= 10 here).
  EXPECT_LT(dense.BellmanResidual(result.values, kGamma), 1e-12);
  EXPECT_TRUE(result.summary.converged());
  EXPECT_LT(result.summary.bellman_residual, 1e-12);
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_terminal(s)) {
      EXPECT_NEAR(result.values[s], 0.0, 1e-13) << "terminal " << s;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    ModelsAndMethods, ExactEvaluationTest,
    ::testing::Combine(::testing::ValuesIn(EvaluationModels()),
                       ::testing::Values(ExactMethod::kLuDeterministic,
                                         ExactMethod::kLuStochastic,
                                         ExactMethod::kKrylovFromZero,
                                         ExactMethod::kKrylovFromGuess)),
    [](const auto& info) {
      return std::get<0>(info.param).name + "_" +
             ExactMethodName(std::get<1>(info.param));
    });

class IterativeEvaluationTest
    : public ::testing::TestWithParam<std::tuple<NamedModel, double>> {};

// Iterative evaluation stops at the first sweep with ||V_k - V_{k-1}|| < tol;
// T_pi is a gamma-contraction, so ||V_k - V^pi|| <= gamma/(1 - gamma) tol <=
// tol/(1 - gamma). The reported bound (residual / (1 - gamma)) must hold as
// well; 1e-12 covers the exact solve's rounding.
TEST_P(IterativeEvaluationTest,
       MatchesExactEvaluationWithinTheContractionBound) {
  const auto& [model, tolerance] = GetParam();
  const Mdp mdp = model.build();
  const DeterministicPolicy policy = RandomDeterministicPolicy(mdp, 77);
  IterativeEvaluationOptions options;
  options.gamma = kGamma;
  options.tolerance = tolerance;
  const EvaluationResult iterative =
      EvaluatePolicyIterative(mdp, policy, options);
  ASSERT_TRUE(iterative.summary.converged()) << iterative.summary.message;
  const std::vector<double> exact =
      EvaluatePolicyExact(mdp, policy, kGamma).values;
  const double error = MaxAbsDifference(iterative.values, exact);
  EXPECT_LE(error, tolerance / (1.0 - kGamma) + 1e-12);
  EXPECT_LE(error, iterative.summary.value_error_bound + 1e-12);
  EXPECT_LT(iterative.summary.last_change, tolerance);
  EXPECT_EQ(iterative.summary.change_history.size(),
            static_cast<size_t>(iterative.summary.iterations));
  // The sweep count against the same iteration written densely from T_pi.
  const DensePolicyModel dense(
      mdp, StochasticPolicy::FromDeterministic(policy, mdp.num_actions()));
  std::vector<double> v(mdp.num_states(), 0.0);
  int sweeps = 0;
  for (double change = tolerance; change >= tolerance;) {
    std::vector<double> next(v.size(), 0.0);
    change = 0.0;
    for (size_t s = 0; s < v.size(); ++s) {
      if (!dense.terminal[s]) {
        double expected_next = 0.0;
        for (size_t s2 = 0; s2 < v.size(); ++s2) {
          expected_next += dense.p_pi[s][s2] * v[s2];
        }
        next[s] = dense.r_pi[s] + kGamma * expected_next;
      }
      change = std::max(change, std::abs(next[s] - v[s]));
    }
    v = next;
    ++sweeps;
  }
  EXPECT_EQ(iterative.summary.iterations, sweeps);
  EXPECT_LE(MaxAbsDifference(iterative.values, v), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(
    ModelsAndTolerances, IterativeEvaluationTest,
    ::testing::Combine(::testing::ValuesIn(EvaluationModels()),
                       ::testing::Values(1e-3, 1e-6, 1e-9)),
    [](const auto& info) {
      return std::get<0>(info.param).name + "_tol1eMinus" +
             std::to_string(-std::lround(std::log10(std::get<1>(info.param))));
    });

TEST(ExactEvaluationFormsTest, DeterministicPolicyEqualsItsStochasticForm) {
  const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  const DeterministicPolicy policy = RandomDeterministicPolicy(mdp, 5);
  const std::vector<double> v = EvaluatePolicyExact(mdp, policy, kGamma).values;
  const std::vector<double> w =
      EvaluatePolicyExact(
          mdp, StochasticPolicy::FromDeterministic(policy, mdp.num_actions()),
          kGamma)
          .values;
  // The same linear system assembled twice: agreement to rounding.
  EXPECT_LE(MaxAbsDifference(v, w), 1e-13);
}

// gamma = 1 where every policy terminates: on the corridor, the undiscounted
// return from every non-terminal state is the final reward 1.
TEST(PolicyEvaluationGammaOneTest, CorridorValuesAreOne) {
  const Mdp mdp = testing::Corridor(7);
  const DeterministicPolicy policy(7, 0);
  const EvaluationResult exact = EvaluatePolicyExact(mdp, policy, 1.0);
  const EvaluationResult uniform =
      EvaluatePolicyExact(mdp, StochasticPolicy(7, 1), 1.0);
  IterativeEvaluationOptions options;
  options.gamma = 1.0;
  const EvaluationResult iterative =
      EvaluatePolicyIterative(mdp, policy, options);
  for (int s = 0; s < 6; ++s) {
    EXPECT_NEAR(exact.values[s], 1.0, 1e-14) << "state " << s;
    EXPECT_NEAR(uniform.values[s], 1.0, 1e-14) << "state " << s;
    EXPECT_NEAR(iterative.values[s], 1.0, 1e-14) << "state " << s;
  }
  EXPECT_TRUE(
      std::isnan(exact.summary.value_error_bound));  // no bound at gamma 1
}

// At gamma = 1 the paying corridor's values are reward (n-1-s), 3e308 at its
// start for 1e308 a step: beyond a double. Each evaluation says it diverged
// rather than report infinities as converged.
TEST(PolicyEvaluationGammaOneTest, ValuesBeyondADoubleAreDivergence) {
  const Mdp mdp = testing::PayingCorridor(4, 1e308);
  const DeterministicPolicy policy(4, 0);
  IterativeEvaluationOptions options;
  options.gamma = 1.0;
  for (const EvaluationResult& result :
       {EvaluatePolicyExact(mdp, policy, 1.0),
        EvaluatePolicyExact(mdp, StochasticPolicy(4, 1), 1.0),
        EvaluatePolicyKrylov(mdp, policy, 1.0, {}),
        EvaluatePolicyIterative(mdp, policy, options)}) {
    SCOPED_TRACE(result.summary.algorithm);
    EXPECT_EQ(result.summary.termination, Termination::kDiverged);
    EXPECT_THAT(result.summary.message,
                HasSubstr("diverged: the values are not finite after"));
  }
}

// At gamma = 1 the policy evaluated must end, not every policy: "left"
// everywhere walks into the lake's left wall for ever, the uniform policy
// reaches the goal from every state.
TEST(PolicyEvaluationGammaOneTest, RefusedWhereThePolicyNeverTerminates) {
  const Mdp lake = BuildFrozenLake(FrozenLake4x4Map());
  const DeterministicPolicy policy(lake.num_states(), 0);
  IterativeEvaluationOptions options;
  options.gamma = 1.0;
  const std::vector<std::function<void()>> calls = {
      [&] { EvaluatePolicyExact(lake, policy, 1.0); },
      [&] { EvaluatePolicyIterative(lake, policy, options); },
  };
  for (const auto& call : calls) {
    try {
      call();
      ADD_FAILURE() << "expected InvalidInput";
    } catch (const InvalidInput& e) {
      EXPECT_THAT(e.what(), HasSubstr("gamma = 1 needs the policy to reach a "
                                      "terminal state from every state"));
    }
  }
  // V = r_pi + P_pi V solved: its residual is rounding.
  const EvaluationResult uniform =
      EvaluatePolicyExact(lake, StochasticPolicy(16, 4), 1.0);
  ASSERT_TRUE(uniform.summary.converged()) << uniform.summary.message;
  EXPECT_LT(uniform.summary.bellman_residual, 1e-9);
}

TEST(PolicyEvaluationTest, PolicyBellmanResidualAtZeroIsTheLargestReward) {
  // At V = 0, T_pi V - V = r_pi, so the residual is max_s |r(s, pi(s))|.
  const Mdp mdp = testing::RandomMdp(20, 3, 4, 2, 9);
  const DeterministicPolicy policy = RandomDeterministicPolicy(mdp, 3);
  double expected = 0.0;
  for (int s = 0; s < 20; ++s) {
    expected = std::max(expected, std::abs(mdp.expected_reward(s, policy[s])));
  }
  EXPECT_EQ(
      PolicyBellmanResidual(mdp, policy, std::vector<double>(20, 0.0), kGamma),
      expected);
}

TEST(PolicyEvaluationTest, IterationLimitIsReported) {
  const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  IterativeEvaluationOptions options;
  options.tolerance = 1e-12;
  options.max_iterations = 2;
  const EvaluationResult result =
      EvaluatePolicyIterative(mdp, DeterministicPolicy(64, 1), options);
  EXPECT_EQ(result.summary.termination, Termination::kIterationLimit);
  EXPECT_EQ(result.summary.iterations, 2);
  EXPECT_THAT(result.summary.message, HasSubstr("NOT CONVERGED"));
}

struct InvalidEvaluationCase {
  std::string name;
  std::function<void(const Mdp&)>
      call;  // on the 4x4 lake: 16 states, 4 actions
  std::string message;
};

std::ostream& operator<<(std::ostream& os, const InvalidEvaluationCase& c) {
  return os << c.name;
}

std::vector<InvalidEvaluationCase> InvalidEvaluationCases() {
  auto iterative = [](auto spoil) {
    return [spoil](const Mdp& mdp) {
      IterativeEvaluationOptions options;
      spoil(options);
      EvaluatePolicyIterative(mdp, DeterministicPolicy(16, 0), options);
    };
  };
  return {
      {"PolicyOfWrongLength",
       [](const Mdp& mdp) {
         EvaluatePolicyExact(mdp, DeterministicPolicy(3, 0), 0.9);
       },
       "policy has 3 actions for 16 states"},
      {"ActionOutOfRange",
       [](const Mdp& mdp) {
         DeterministicPolicy policy(16, 0);
         policy[7] = -1;
         EvaluatePolicyExact(mdp, policy, 0.9);
       },
       "state 7 has action -1, out of range [0, 4)"},
      {"StochasticRowNotADistribution",
       [](const Mdp& mdp) {
         StochasticPolicy policy(16, 4);
         policy.mutable_row(3)[2] = 0.15;  // row sums to 0.9
         EvaluatePolicyExact(mdp, policy, 0.9);
       },
       "state 3 probabilities sum to 0.9"},
      {"StochasticPolicyOfWrongShape",
       [](const Mdp& mdp) {
         EvaluatePolicyExact(mdp, StochasticPolicy(16, 3), 0.9);
       },
       "policy is 16 states x 3 actions, the MDP 16 x 4"},
      {"ExactGammaAboveOne",
       [](const Mdp& mdp) {
         EvaluatePolicyExact(mdp, DeterministicPolicy(16, 0), 2);
       },
       "gamma must be in [0, 1], got 2"},
      {"IterativeZeroTolerance", iterative([](auto& o) { o.tolerance = 0.0; }),
       "tolerance must be a positive number"},
      {"IterativeGammaAboveOne", iterative([](auto& o) { o.gamma = 1.5; }),
       "gamma must be in [0, 1], got 1.5"},
      {"IterativeMaxIterationsZero",
       iterative([](auto& o) { o.max_iterations = 0; }),
       "max iterations must be at least 1, got 0"},
  };
}

class InvalidEvaluationTest
    : public ::testing::TestWithParam<InvalidEvaluationCase> {};

TEST_P(InvalidEvaluationTest, ThrowsInvalidInputNamingTheProblem) {
  const Mdp lake = BuildFrozenLake(FrozenLake4x4Map());
  try {
    GetParam().call(lake);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr(GetParam().message));
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, InvalidEvaluationTest,
                         ::testing::ValuesIn(InvalidEvaluationCases()),
                         [](const auto& info) { return info.param.name; });

// The Krylov solver takes every sum per fixed block of states in block order:
// on 1 and 2 threads its values are the same to the last bit. A lake of 9216
// states spans three blocks.
TEST(KrylovEvaluationTest, SameValuesOnOneAndTwoThreads) {
  const Mdp mdp = BuildFrozenLake(RandomLakeMap(96, 96, 0.1, 4));
  const DeterministicPolicy policy(mdp.num_states(), 1);
  const EvaluationResult one = EvaluatePolicyKrylov(mdp, policy, 0.99, {}, 1);
  const EvaluationResult two = EvaluatePolicyKrylov(mdp, policy, 0.99, {}, 2);
  ASSERT_TRUE(one.summary.converged()) << one.summary.message;
  EXPECT_THAT(one.summary.message, HasSubstr("BiCGSTAB"));
  EXPECT_EQ(one.values, two.values);
}

// The solver stops once its residual is within the target, and the residual
// of the values it leaves, computed here from the model's rows, agrees with
// the one it reports (the recurrence drifts by rounding only).
TEST(KrylovEvaluationTest, StopsWithinTheTargetOfTheTrueResidual) {
  const Mdp mdp = testing::RandomMdp(3000, 3, 4, 10, 8);
  const DeterministicPolicy policy(mdp.num_states(), 2);
  constexpr double kGamma = 0.99;
  internal::PolicyKrylovSolver solver(mdp, kGamma, 2);
  for (const double target : {1e-2, 1e-6, 1e-11}) {
    std::vector<double> v(mdp.num_states(), 0.0);
    const internal::PolicyKrylovSolver::Outcome outcome =
        solver.Solve(policy, target, 1000, v);
    ASSERT_TRUE(outcome.reached) << "target " << target;
    EXPECT_LE(outcome.residual, target);
    EXPECT_NEAR(PolicyBellmanResidual(mdp, policy, v, kGamma), outcome.residual,
                1e-12 + 1e-3 * target)
        << "target " << target;
  }
}

}  // namespace
}  // namespace bellman
