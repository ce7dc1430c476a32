#include "bellman/algorithms/planning/planning.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "bellman/algorithms/planning/greedy.h"
#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/test_models.h"
#include "bellman/worlds/frozen_lake.h"
#include "bellman/worlds/world_registry.h"

namespace bellman {
namespace {

using testing::MaxAbsDifference;
using testing::NamedModel;

using ::testing::HasSubstr;
using ::testing::Not;

// Plan()'s algorithms, read from its name table: all but the LP, which needs
// a backend (lp_planning_test.cc; algorithms/planners_test.cc runs every
// registered planner, the LP included).
std::vector<PlanningAlgorithm> IterativeAlgorithms() {
  std::vector<PlanningAlgorithm> algorithms;
  for (const std::string& name : PlanningAlgorithmNames()) {
    const PlanningAlgorithm algorithm = ParsePlanningAlgorithm(name);
    if (algorithm != PlanningAlgorithm::kLinearProgram) {
      algorithms.push_back(algorithm);
    }
  }
  return algorithms;
}

const std::vector<PlanningAlgorithm> kAlgorithms = IterativeAlgorithms();

// "value-iteration" -> "ValueIteration", for test names.
std::string CamelName(PlanningAlgorithm algorithm) {
  std::string name;
  bool upper = true;
  for (const char* c = PlanningAlgorithmName(algorithm); *c; ++c) {
    if (*c == '-') {
      upper = true;
    } else {
      name += upper ? static_cast<char>(std::toupper(*c)) : *c;
      upper = false;
    }
  }
  return name;
}

PlanningOptions Options(PlanningAlgorithm algorithm, double gamma,
                        double tolerance) {
  PlanningOptions options;
  options.algorithm = algorithm;
  options.gamma = gamma;
  options.tolerance = tolerance;
  return options;
}

// The model read through its dense export T[s][a][s'] and r(s,a), as the course
// skeleton reads it: the oracle side of these tests never touches the CSR
// arrays or the library's backups. A terminal state is a self-loop paying 0, so
// from V = 0 its value stays 0, as in the sparse model.
class DenseModel {
 public:
  explicit DenseModel(const Mdp& mdp) : mdp_(mdp), t_(mdp.ToDense()) {}

  int num_states() const { return t_.num_states(); }
  int num_actions() const { return t_.num_actions(); }

  double Q(int s, int a, const std::vector<double>& v, double gamma) const {
    double expected_next = 0.0;
    for (int next = 0; next < num_states(); ++next) {
      expected_next += t_(s, a, next) * v[next];
    }
    return mdp_.expected_reward(s, a) + gamma * expected_next;
  }

  double MaxQ(int s, const std::vector<double>& v, double gamma) const {
    double best = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < num_actions(); ++a)
      best = std::max(best, Q(s, a, v, gamma));
    return best;
  }

  // ||T V - V||_inf for the optimality operator.
  double OptimalityResidual(const std::vector<double>& v, double gamma) const {
    double residual = 0.0;
    for (int s = 0; s < num_states(); ++s) {
      residual = std::max(residual, std::abs(MaxQ(s, v, gamma) - v[s]));
    }
    return residual;
  }

 private:
  const Mdp& mdp_;
  DenseTransitions t_;
};

// Value iteration straight from the definition: V_0 = 0, V_k(s) = max_a
// Q_{k-1}(s,a), stop at the first k with ||V_k - V_{k-1}||_inf < tolerance. In
// place (Gauss-Seidel) if asked: states updated in index order, each using the
// newest values.
struct DenseViResult {
  std::vector<double> values;
  int iterations = 0;
  std::vector<double> changes;
};

DenseViResult DenseValueIteration(const Mdp& mdp, double gamma,
                                  double tolerance, int max_iterations,
                                  bool in_place) {
  const DenseModel model(mdp);
  const int S = model.num_states();
  DenseViResult result;
  std::vector<double> v(S, 0.0);
  for (int k = 1; k <= max_iterations; ++k) {
    std::vector<double> next = v;
    double change = 0.0;
    for (int s = 0; s < S; ++s) {
      next[s] = model.MaxQ(s, in_place ? next : v, gamma);
      change = std::max(change, std::abs(next[s] - v[s]));
    }
    v = next;
    result.iterations = k;
    result.changes.push_back(change);
    if (change < tolerance) break;
  }
  result.values = v;
  return result;
}

// ---------------------------------------------------------------------------------
// Models every planner is run on.

std::vector<NamedModel> PlanningModels() {
  std::vector<NamedModel> models = testing::WorldModels();
  for (uint64_t seed : {1, 2, 3}) {
    models.push_back({"random40_seed" + std::to_string(seed), [seed] {
                        return testing::RandomMdp(40, 4, 5, 3, seed);
                      }});
  }
  models.push_back({"random30_no_terminals",
                    [] { return testing::RandomMdp(30, 3, 4, 0, 11); }});
  return models;
}

// A chain 0 -> 1 -> ... -> n-1 (terminal) with two actions: 0 stays put (reward
// 0), 1 moves right (reward 1 on entering n-1). From V = 0 (or the all-"stay"
// policy) every planner learns one more state per iteration, from the end
// backwards: value iteration's sweep k sets V(n-1-k) = gamma^(k-1)
// (Gauss-Seidel sweeps in index order, so information against that order also
// moves one state per sweep), and policy iteration switches exactly state n-1-k
// at step k. So each needs n - 1 iterations that change something and one more
// to see that nothing changes: n.
Mdp ChainWithStayAction(int n) {
  MdpBuilder builder(n, 2);
  for (int s = 0; s + 1 < n; ++s) builder.AddTransition(s, 0, s, 1.0, 0.0);
  for (int s = 0; s + 1 < n; ++s) {
    builder.AddTransition(s, 1, s + 1, 1.0, s + 1 == n - 1 ? 1.0 : 0.0);
  }
  builder.SetTerminal(n - 1);
  return std::move(builder).Build();
}

// ---------------------------------------------------------------------------------
// Closed forms.

class CorridorTest
    : public ::testing::TestWithParam<std::tuple<PlanningAlgorithm, double>> {};

// V(s) = gamma^(n-2-s) for s < n-1 and 0 at the terminal end; with gamma = 1
// (every policy terminates on a corridor) that is 1 everywhere but the end.
// Deterministic, so every algorithm is exact up to the rounding of n products:
// 1e-14.
TEST_P(CorridorTest, ValuesMatchTheClosedForm) {
  const auto [algorithm, gamma] = GetParam();
  constexpr int n = 8;
  const Mdp mdp = testing::Corridor(n);
  const PlanningResult result = Plan(mdp, Options(algorithm, gamma, 1e-12));
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  for (int s = 0; s + 1 < n; ++s) {
    EXPECT_NEAR(result.values[s], std::pow(gamma, n - 2 - s), 1e-14)
        << "state " << s;
  }
  EXPECT_EQ(result.values[n - 1], 0.0);
  if (gamma == 1.0) {
    // No a-posteriori bound exists at gamma = 1 (summary.h).
    EXPECT_TRUE(std::isnan(result.summary.value_error_bound));
    EXPECT_TRUE(std::isnan(result.summary.policy_loss_bound));
  }
}

INSTANTIATE_TEST_SUITE_P(
    AlgorithmsAndDiscounts, CorridorTest,
    ::testing::Combine(::testing::ValuesIn(kAlgorithms),
                       ::testing::Values(0.0, 0.5, 0.9, 1.0)),
    [](const auto& info) {
      // gamma 0.9 -> "Gamma0p9".
      std::string gamma = internal::FormatNumber(std::get<1>(info.param));
      std::replace(gamma.begin(), gamma.end(), '.', 'p');
      return CamelName(std::get<0>(info.param)) + "_Gamma" + gamma;
    });

class TwoStateTest : public ::testing::TestWithParam<PlanningAlgorithm> {};

// Two states, no terminal, gamma = 0.9.
//   state 0: a0 stays, paying 1;  a1 moves to 1 w.p. 1/2 (else stays), paying
//   0. state 1: a0 stays, paying 2;  a1 moves back to 0, paying 0.
// By hand: staying in 1 forever is worth 2 / (1 - 0.9) = 20, and going back
// (0.9 V(0)) cannot beat it while V(0) < 22. In 0, staying forever is worth 10;
// trying to leave solves V(0) = 0.9 (V(0)/2 + 20/2), V(0) = 9 / 0.55 = 180/11 =
// 16.36 > 10. Checks: Q(0, a0) = 1 + 0.9 * 180/11 = 15.7 < 16.36, Q(1, a1) =
// 14.7 < 20. So V* = (180/11, 20) and pi* = (1, 0).
TEST_P(TwoStateTest, MatchesTheHandSolution) {
  MdpBuilder builder(2, 2);
  builder.AddTransition(0, 0, 0, 1.0, 1.0);
  builder.AddTransition(0, 1, 1, 0.5, 0.0);
  builder.AddTransition(0, 1, 0, 0.5, 0.0);
  builder.AddTransition(1, 0, 1, 1.0, 2.0);
  builder.AddTransition(1, 1, 0, 1.0, 0.0);
  const Mdp mdp = std::move(builder).Build();
  const PlanningResult result = Plan(mdp, Options(GetParam(), 0.9, 1e-13));
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  // A stopping tolerance of 1e-13 leaves an error of at most 1e-13 / (1 - 0.9)
  // = 1e-12 (modified PI's bound; VI's is smaller); 1e-11 leaves room for
  // rounding.
  EXPECT_NEAR(result.values[0], 180.0 / 11.0, 1e-11);
  EXPECT_NEAR(result.values[1], 20.0, 1e-11);
  EXPECT_EQ(result.policy, (DeterministicPolicy{1, 0}));
}

INSTANTIATE_TEST_SUITE_P(Algorithms, TwoStateTest,
                         ::testing::ValuesIn(kAlgorithms),
                         [](const auto& info) {
                           return CamelName(info.param);
                         });

// ---------------------------------------------------------------------------------
// Every algorithm on every model: the same answer, and the theory's laws.

class PlanningAgreementTest : public ::testing::TestWithParam<
                                  std::tuple<NamedModel, PlanningAlgorithm>> {};

std::string ModelAndAlgorithmName(
    const ::testing::TestParamInfo<std::tuple<NamedModel, PlanningAlgorithm>>&
        info) {
  return std::get<0>(info.param).name + "_" +
         CamelName(std::get<1>(info.param));
}

// Tolerance 1e-13 stops each algorithm within about 1e-12 of V* (its error
// bound); exact evaluation adds ~1e-14. So 1e-10 between any two answers is
// generous yet far below any real disagreement (FrozenLake's values differ by
// 1e-3 and more).
TEST_P(PlanningAgreementTest,
       AllAlgorithmsAgreeWithExactEvaluationAndEachOther) {
  const auto& [model, algorithm] = GetParam();
  const Mdp mdp = model.build();
  constexpr double kGamma = 0.9;
  const PlanningResult result = Plan(mdp, Options(algorithm, kGamma, 1e-13));
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  ASSERT_EQ(result.values.size(), static_cast<size_t>(mdp.num_states()));
  ASSERT_EQ(result.policy.size(), static_cast<size_t>(mdp.num_states()));

  const std::vector<double> v_pi =
      EvaluatePolicyExact(mdp, result.policy, kGamma).values;
  EXPECT_LE(MaxAbsDifference(result.values, v_pi), 1e-10);

  const PlanningResult reference =
      Plan(mdp, Options(PlanningAlgorithm::kPolicyIteration, kGamma, 1e-13));
  EXPECT_LE(MaxAbsDifference(result.values, reference.values), 1e-10);

  // The Bellman optimality equation at the fixed point, checked on the dense
  // model.
  const DenseModel dense(mdp);
  const double residual = dense.OptimalityResidual(result.values, kGamma);
  EXPECT_LT(residual, 1e-10);
  // The summary reports the same residual (two summations of the same terms).
  EXPECT_NEAR(result.summary.bellman_residual, residual, 1e-12);

  // The returned policy is greedy in the returned values.
  for (int s = 0; s < mdp.num_states(); ++s) {
    EXPECT_GE(dense.Q(s, result.policy[s], result.values, kGamma),
              dense.MaxQ(s, result.values, kGamma) - 1e-10)
        << "state " << s;
  }
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_terminal(s)) {
      EXPECT_EQ(result.values[s], 0.0) << "terminal " << s;
    }
  }
}

// A-posteriori bounds (summary.h), at loose tolerances where they are not
// vacuous:
// ||V - V*|| <= value_error_bound and ||V^pi - V*|| <= policy_loss_bound, with
// V* from policy iteration and V^pi from exact evaluation of the returned
// policy. Both oracles are accurate to ~1e-14; 1e-12 of slack absorbs that.
class PlanningBoundsTest
    : public ::testing::TestWithParam<
          std::tuple<NamedModel, PlanningAlgorithm, double>> {};

TEST_P(PlanningBoundsTest, ErrorBoundsHold) {
  const auto& [model, algorithm, tolerance] = GetParam();
  const Mdp mdp = model.build();
  constexpr double kGamma = 0.9;
  const PlanningResult result =
      Plan(mdp, Options(algorithm, kGamma, tolerance));
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  const std::vector<double> v_star =
      Plan(mdp, Options(PlanningAlgorithm::kPolicyIteration, kGamma, 1e-13))
          .values;
  const std::vector<double> v_pi =
      EvaluatePolicyExact(mdp, result.policy, kGamma).values;
  const Summary& summary = result.summary;
  ASSERT_FALSE(std::isnan(summary.value_error_bound));
  EXPECT_LE(MaxAbsDifference(result.values, v_star),
            summary.value_error_bound + 1e-12);
  EXPECT_LE(MaxAbsDifference(v_pi, v_star), summary.policy_loss_bound + 1e-12);
  // The bounds are the documented functions of the residuals (planning.h):
  // at most the residual bound, and the policy's loss adds what T_pi leaves.
  // The rounding term is below 1e-12 on these models (values below 10).
  EXPECT_LE(summary.value_error_bound,
            summary.bellman_residual / (1.0 - kGamma) + 1e-12);
  EXPECT_NEAR(
      summary.policy_loss_bound,
      summary.value_error_bound +
          PolicyBellmanResidual(mdp, result.policy, result.values, kGamma) /
              (1.0 - kGamma),
      1e-12);
  EXPECT_NEAR(summary.bellman_residual,
              DenseModel(mdp).OptimalityResidual(result.values, kGamma), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(
    ModelsAndAlgorithms, PlanningAgreementTest,
    ::testing::Combine(::testing::ValuesIn(PlanningModels()),
                       ::testing::ValuesIn(kAlgorithms)),
    ModelAndAlgorithmName);

INSTANTIATE_TEST_SUITE_P(
    ModelsAlgorithmsAndTolerances, PlanningBoundsTest,
    ::testing::Combine(::testing::ValuesIn(PlanningModels()),
                       ::testing::ValuesIn(kAlgorithms),
                       ::testing::Values(1e-1, 1e-2, 1e-3)),
    [](const auto& info) {
      return std::get<0>(info.param).name + "_" +
             CamelName(std::get<1>(info.param)) + "_tol1eMinus" +
             std::to_string(-std::lround(std::log10(std::get<2>(info.param))));
    });

class PolicyIterationTest : public ::testing::TestWithParam<NamedModel> {};

// Optimality of PI's answer: no action improves on its policy by more than
// 1e-10 (the tie tolerance), and its values are V^pi: Q(s, pi(s)) = V(s).
TEST_P(PolicyIterationTest, NoActionImprovesOnThePolicy) {
  const Mdp mdp = GetParam().build();
  constexpr double kGamma = 0.9;
  const PlanningResult result =
      Plan(mdp, Options(PlanningAlgorithm::kPolicyIteration, kGamma, 1e-13));
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  const DenseModel dense(mdp);
  for (int s = 0; s < mdp.num_states(); ++s) {
    // Exact evaluation solves to ~1e-14; 1e-12 is loose for that.
    EXPECT_NEAR(dense.Q(s, result.policy[s], result.values, kGamma),
                result.values[s], 1e-12)
        << "state " << s;
    for (int a = 0; a < mdp.num_actions(); ++a) {
      EXPECT_LE(dense.Q(s, a, result.values, kGamma), result.values[s] + 1e-10)
          << "state " << s << " action " << a;
    }
  }
  EXPECT_LT(dense.OptimalityResidual(result.values, kGamma), 1e-10);
}

// Started from an optimal policy, Howard's PI has nothing to improve: one step.
// Started from a random policy, it reaches the same values.
TEST_P(PolicyIterationTest, InitialPolicyIsHonoured) {
  const Mdp mdp = GetParam().build();
  PlanningOptions options =
      Options(PlanningAlgorithm::kPolicyIteration, 0.9, 1e-13);
  const PlanningResult optimal = Plan(mdp, options);

  options.initial_policy = optimal.policy;
  const PlanningResult restarted = Plan(mdp, options);
  EXPECT_EQ(restarted.summary.iterations, 1);
  EXPECT_EQ(restarted.policy, optimal.policy);

  Rng rng(17);
  options.initial_policy.assign(mdp.num_states(), 0);
  for (int& a : options.initial_policy) {
    a = static_cast<int>(UniformIndex(rng, mdp.num_actions()));
  }
  const PlanningResult from_random = Plan(mdp, options);
  ASSERT_TRUE(from_random.summary.converged());
  EXPECT_LE(MaxAbsDifference(from_random.values, optimal.values), 1e-10);
}

INSTANTIATE_TEST_SUITE_P(Models, PolicyIterationTest,
                         ::testing::ValuesIn(PlanningModels()),
                         [](const auto& info) { return info.param.name; });

// Above 5000 states policy iteration evaluates by BiCGSTAB from the previous
// values (planning.cc) rather than by LU; the answer must not change. 80x80 =
// 6400 states, too many for the dense oracle (1.3 GB), so the checks are
// against value iteration and against LU evaluation of the returned policy;
// BiCGSTAB's relative residual of 1e-14 leaves errors ~1e-12, inside 1e-10.
TEST(PolicyIterationLargeModelTest, KrylovEvaluationGivesTheSameAnswer) {
  const Mdp mdp = BuildFrozenLake(RandomLakeMap(80, 80, 0.2, 5));
  ASSERT_GT(mdp.num_states(), 5000);
  constexpr double kGamma = 0.9;
  const PlanningResult pi =
      Plan(mdp, Options(PlanningAlgorithm::kPolicyIteration, kGamma, 1e-13));
  ASSERT_TRUE(pi.summary.converged()) << pi.summary.message;
  const PlanningResult vi =
      Plan(mdp, Options(PlanningAlgorithm::kValueIteration, kGamma, 1e-13));
  ASSERT_TRUE(vi.summary.converged()) << vi.summary.message;
  EXPECT_LE(MaxAbsDifference(pi.values, vi.values), 1e-10);
  EXPECT_LE(MaxAbsDifference(
                pi.values, EvaluatePolicyExact(mdp, pi.policy, kGamma).values),
            1e-10);
  EXPECT_LT(pi.summary.bellman_residual, 1e-10);
}

// ---------------------------------------------------------------------------------
// Iteration counts and the iteration limit.

class IterationCountTest : public ::testing::TestWithParam<PlanningAlgorithm> {
};

TEST_P(IterationCountTest, ChainTakesExactlyNIterations) {
  constexpr int n = 10;
  const Mdp mdp = ChainWithStayAction(n);
  const PlanningResult result = Plan(mdp, Options(GetParam(), 0.9, 1e-13));
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_EQ(result.summary.iterations, n);
  for (int s = 0; s + 1 < n; ++s) {
    EXPECT_NEAR(result.values[s], std::pow(0.9, n - 2 - s), 1e-14);
    EXPECT_EQ(result.policy[s], 1) << "state " << s;
  }
}

TEST_P(IterationCountTest, IterationLimitIsReportedNotThrown) {
  const Mdp mdp = ChainWithStayAction(10);  // needs 10 iterations, see above
  PlanningOptions options = Options(GetParam(), 0.9, 1e-13);
  options.max_iterations = 3;
  const PlanningResult result = Plan(mdp, options);
  EXPECT_EQ(result.summary.termination, Termination::kIterationLimit);
  EXPECT_FALSE(result.summary.converged());
  EXPECT_EQ(result.summary.iterations, 3);
  EXPECT_THAT(result.summary.message, HasSubstr("NOT CONVERGED"));
  EXPECT_EQ(result.values.size(), 10u);
  if (GetParam() == PlanningAlgorithm::kPolicyIteration) {
    // planning.cc evaluates the last policy so that values and policy belong
    // together.
    EXPECT_LE(
        MaxAbsDifference(result.values,
                         EvaluatePolicyExact(mdp, result.policy, 0.9).values),
        1e-12);
  }
}

// `iterations` is the number of sweeps (improvement steps): with one fewer
// allowed, the same run must stop short of convergence.
TEST_P(IterationCountTest, OneIterationFewerDoesNotConverge) {
  const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  PlanningOptions options = Options(GetParam(), 0.9, 1e-3);
  const PlanningResult full = Plan(mdp, options);
  ASSERT_TRUE(full.summary.converged());
  EXPECT_EQ(
      full.summary.change_history.size(),
      static_cast<size_t>(GetParam() == PlanningAlgorithm::kPolicyIteration
                              ? full.summary.iterations - 1  // no change at 1
                              : full.summary.iterations));
  if (full.summary.iterations == 1) return;  // nothing shorter to try
  options.max_iterations = full.summary.iterations - 1;
  const PlanningResult cut = Plan(mdp, options);
  EXPECT_EQ(cut.summary.termination, Termination::kIterationLimit);
  EXPECT_EQ(cut.summary.iterations, full.summary.iterations - 1);
}

INSTANTIATE_TEST_SUITE_P(Algorithms, IterationCountTest,
                         ::testing::ValuesIn(kAlgorithms),
                         [](const auto& info) {
                           return CamelName(info.param);
                         });

// ---------------------------------------------------------------------------------
// The course: FrozenLake with gamma 0.9, tolerance 1e-3 (the defaults).

class CourseOracleTest : public ::testing::TestWithParam<
                             std::tuple<std::string, PlanningAlgorithm>> {};

// Plan() against the tiny dense value iteration above, on the course's maps
// with the course's defaults: same number of sweeps, same values. Both sum the
// same products in the same order of next states, so 1e-12 is generous.
TEST_P(CourseOracleTest, MatchesDenseValueIterationFromTheDefinition) {
  const auto& [world, algorithm] = GetParam();
  const Mdp mdp = FindWorld(world).Build();
  PlanningOptions options;  // the course's defaults
  options.algorithm = algorithm;
  ASSERT_EQ(options.gamma, 0.9);
  ASSERT_EQ(options.tolerance, 1e-3);
  ASSERT_EQ(options.max_iterations, 1000);
  const PlanningResult result = Plan(mdp, options);
  const DenseViResult oracle = DenseValueIteration(
      mdp, options.gamma, options.tolerance, options.max_iterations,
      /*in_place=*/algorithm == PlanningAlgorithm::kGaussSeidel);
  ASSERT_TRUE(result.summary.converged());
  ASSERT_LT(oracle.changes.back(),
            options.tolerance);  // the oracle converged too
  EXPECT_EQ(result.summary.iterations, oracle.iterations);
  EXPECT_LE(MaxAbsDifference(result.values, oracle.values), 1e-12);
  ASSERT_EQ(result.summary.change_history.size(), oracle.changes.size());
  for (size_t k = 0; k < oracle.changes.size(); ++k) {
    EXPECT_NEAR(result.summary.change_history[k], oracle.changes[k], 1e-12)
        << "sweep " << k + 1;
  }
  EXPECT_DOUBLE_EQ(result.summary.last_change, oracle.changes.back());
}

INSTANTIATE_TEST_SUITE_P(
    Maps, CourseOracleTest,
    ::testing::Combine(::testing::Values("frozenlake8x8", "frozenlake4x4"),
                       ::testing::Values(PlanningAlgorithm::kValueIteration,
                                         PlanningAlgorithm::kGaussSeidel)),
    [](const auto& info) {
      return std::get<0>(info.param) + "_" + CamelName(std::get<1>(info.param));
    });

// At the course's loose tolerance, value iteration's greedy policy is still
// optimal (it agrees with PI's on every non-terminal state, up to FrozenLake's
// real ties), and its values are within its own reported bound of V*.
TEST(CourseDefaultsTest,
     ValueIterationAgreesWithPolicyIterationOnTheEightByEight) {
  const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  const PlanningResult vi = Plan(mdp, PlanningOptions{});
  PlanningOptions pi_options;
  pi_options.algorithm = PlanningAlgorithm::kPolicyIteration;
  const PlanningResult pi = Plan(mdp, pi_options);
  ASSERT_TRUE(vi.summary.converged());
  ASSERT_TRUE(pi.summary.converged());
  const PolicyAgreement agreement = ComparePolicies(
      mdp, vi.policy, pi.policy, pi.values, 0.9, kDefaultTieTolerance);
  EXPECT_EQ(agreement.within_ties, 1.0);
  EXPECT_TRUE(agreement.disagreeing_states.empty())
      << "first disagreeing state " << agreement.disagreeing_states.front();
  EXPECT_LE(MaxAbsDifference(vi.values, pi.values),
            vi.summary.value_error_bound);
}

// ---------------------------------------------------------------------------------
// Values at the edge of a double.

class RangeTest : public ::testing::TestWithParam<PlanningAlgorithm> {};

// At gamma = 1 no bound precedes the run (CheckValueRange has none), and the
// corridor's values are reward (n-1-s): 1e308 per step makes the state two
// steps from the end worth 2e308, beyond a double. Every planner must stop
// and say so rather than call infinities converged.
TEST_P(RangeTest, OverflowAtGammaOneIsDivergence) {
  const PlanningResult result =
      Plan(testing::PayingCorridor(4, 1e308), Options(GetParam(), 1.0, 1e-3));
  EXPECT_EQ(result.summary.termination, Termination::kDiverged);
  EXPECT_FALSE(result.summary.answered());
  EXPECT_THAT(result.summary.message,
              HasSubstr("diverged: the values are not finite after"));
  EXPECT_THAT(result.summary.BriefReport(), Not(HasSubstr("converged")));
}

// Just below: 5e307 a step sums to 1.5e308, a double, and exactly (sums of
// equal powers-of-two multiples are exact).
TEST_P(RangeTest, TheLargestFiniteValuesAtGammaOneAreExact) {
  const double reward = 5e307;
  const PlanningResult result =
      Plan(testing::PayingCorridor(4, reward), Options(GetParam(), 1.0, 1e-3));
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_EQ(result.values, (std::vector<double>{reward + reward + reward,
                                                reward + reward, reward, 0.0}));
}

// V* and every iterate are homogeneous in the rewards: scaling them, the
// tolerance and the tie tolerance by c scales the run by c. With c = 2^1018
// (2.8e306; the 4x4 lake's values at gamma 0.5 stay within 2c, below
// kLargestValue) every product with c is exact in binary, so the scaled run
// must be c times the unscaled one bit for bit, with the same policy and
// iteration count: answers near the limit are as right as small ones.
TEST_P(RangeTest, ValuesNearTheLimitAreTheScaledValues) {
  const double c = std::ldexp(1.0, 1018);
  FrozenLakeDynamics scaled;
  scaled.reward_hole *= c;
  scaled.reward_goal *= c;
  PlanningOptions options = Options(GetParam(), 0.5, 1e-12);
  const PlanningResult base =
      Plan(BuildFrozenLake(FrozenLake4x4Map()), options);
  options.tolerance *= c;
  options.tie_tolerance *= c;
  const PlanningResult large =
      Plan(BuildFrozenLake(FrozenLake4x4Map(), scaled), options);
  ASSERT_TRUE(base.summary.converged()) << base.summary.message;
  ASSERT_TRUE(large.summary.converged()) << large.summary.message;
  EXPECT_EQ(large.summary.iterations, base.summary.iterations);
  EXPECT_EQ(large.policy, base.policy);
  for (size_t s = 0; s < base.values.size(); ++s) {
    EXPECT_EQ(large.values[s], c * base.values[s]) << "state " << s;
  }
  EXPECT_EQ(large.summary.value_error_bound,
            c * base.summary.value_error_bound);
}

// The same rewards at gamma 0.99 would reach 2.8e308: refused before any
// sweep, naming the reward and gamma.
TEST_P(RangeTest, RewardsWhoseValuesOverflowAreRefused) {
  FrozenLakeDynamics huge;
  huge.reward_frozen = 1.7e308;
  try {
    Plan(BuildFrozenLake(FrozenLake4x4Map(), huge),
         Options(GetParam(), 0.99, 1e-3));
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("the reward 1.7e+308"));
    EXPECT_THAT(e.what(), HasSubstr("at gamma 0.99"));
  }
}

INSTANTIATE_TEST_SUITE_P(Algorithms, RangeTest,
                         ::testing::ValuesIn(kAlgorithms),
                         [](const auto& info) {
                           return CamelName(info.param);
                         });

// A bound that overflowed is true but says nothing: the reports call it no
// bound, never "<= inf", and a diverged run is named as such.
TEST(SummaryTest, ReportsSayWhatOverflowedAndWhatDiverged) {
  Summary summary;
  summary.algorithm = "value-iteration";
  summary.termination = Termination::kIterationLimit;
  summary.message = "NOT CONVERGED";
  summary.bellman_residual = 1e307;
  summary.value_error_bound = std::numeric_limits<double>::infinity();
  summary.policy_loss_bound = std::numeric_limits<double>::infinity();
  EXPECT_THAT(summary.BriefReport(),
              HasSubstr("no error bound (residual / (1 - gamma) exceeds a "
                        "double)"));
  EXPECT_THAT(summary.BriefReport(), Not(HasSubstr("inf")));
  EXPECT_THAT(summary.FullReport(),
              HasSubstr("|V - V*| bound     beyond a double"));
  summary.value_error_bound = 1e300;
  EXPECT_THAT(summary.BriefReport(),
              HasSubstr("|V - V*| <= 1e+300, no policy loss bound"));
  summary.termination = Termination::kDiverged;
  EXPECT_STREQ(TerminationName(summary.termination), "diverged");
  EXPECT_FALSE(summary.answered());
  EXPECT_FALSE(summary.converged());
}

// ---------------------------------------------------------------------------------
// Invalid input.

TEST(PlanTest, GammaOneIsRefusedWhereSomePolicyNeverTerminates) {
  PlanningOptions options;
  options.gamma = 1.0;
  try {
    Plan(BuildFrozenLake(FrozenLake8x8Map()), options);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("gamma = 1"));
  }
}

struct InvalidOptionsCase {
  std::string name;
  std::function<void(PlanningOptions&)> spoil;
  std::string message;
  bool detected_by_is_valid;  // without the model
};

std::ostream& operator<<(std::ostream& os, const InvalidOptionsCase& c) {
  return os << c.name;
}

std::vector<InvalidOptionsCase> InvalidOptionsCases() {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  return {
      {"NegativeTolerance", [](PlanningOptions& o) { o.tolerance = -1e-3; },
       "tolerance must be a positive number, got -0.001", true},
      {"ZeroTolerance", [](PlanningOptions& o) { o.tolerance = 0.0; },
       "tolerance must be a positive number, got 0", true},
      {"NaNTolerance", [](PlanningOptions& o) { o.tolerance = kNaN; },
       "tolerance must be a positive number", true},
      {"GammaAboveOne", [](PlanningOptions& o) { o.gamma = 1.5; },
       "gamma must be in [0, 1], got 1.5", true},
      {"NegativeGamma", [](PlanningOptions& o) { o.gamma = -0.5; },
       "gamma must be in [0, 1], got -0.5", true},
      {"MaxIterationsZero", [](PlanningOptions& o) { o.max_iterations = 0; },
       "max iterations must be at least 1, got 0", true},
      {"EvaluationSweepsZero",
       [](PlanningOptions& o) {
         o.algorithm = PlanningAlgorithm::kModifiedPolicyIteration;
         o.evaluation_sweeps = 0;
       },
       "evaluation sweeps must be at least 1, got 0", true},
      {"NegativeEpsilon", [](PlanningOptions& o) { o.epsilon = -1.0; },
       "epsilon must be a number >= 0 (0: off), got -1", true},
      {"NaNEpsilon", [](PlanningOptions& o) { o.epsilon = kNaN; },
       "epsilon must be a number >= 0 (0: off), got nan", true},
      {"EpsilonAtGammaOne",
       [](PlanningOptions& o) {
         o.epsilon = 1e-6;
         o.gamma = 1.0;
       },
       "epsilon needs gamma < 1", true},
      {"NegativeTieTolerance",
       [](PlanningOptions& o) { o.tie_tolerance = -1.0; },
       "tie tolerance must be a number >= 0", true},
      {"InitialPolicyOfWrongLength",
       [](PlanningOptions& o) {
         o.algorithm = PlanningAlgorithm::kPolicyIteration;
         o.initial_policy = {0, 1, 2};
       },
       "policy has 3 actions for 64 states", false},
      {"InitialPolicyActionOutOfRange",
       [](PlanningOptions& o) {
         o.algorithm = PlanningAlgorithm::kPolicyIteration;
         o.initial_policy.assign(64, 0);
         o.initial_policy[5] = 4;
       },
       "state 5 has action 4, out of range [0, 4)", false},
      {"GammaOneOnTheLake", [](PlanningOptions& o) { o.gamma = 1.0; },
       "gamma = 1", false},
  };
}

class InvalidOptionsTest : public ::testing::TestWithParam<InvalidOptionsCase> {
};

TEST_P(InvalidOptionsTest, PlanThrowsInvalidInputNamingTheProblem) {
  const InvalidOptionsCase& c = GetParam();
  PlanningOptions options;
  c.spoil(options);
  std::string error;
  EXPECT_EQ(options.IsValid(&error), !c.detected_by_is_valid);
  if (c.detected_by_is_valid) {
    EXPECT_THAT(error, HasSubstr(c.message));
  }
  const Mdp lake = BuildFrozenLake(FrozenLake8x8Map());  // 64 states, 4 actions
  try {
    Plan(lake, options);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr(c.message));
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, InvalidOptionsTest,
                         ::testing::ValuesIn(InvalidOptionsCases()),
                         [](const auto& info) { return info.param.name; });

TEST(PlanningAlgorithmNamesTest, EveryNameParsesBackToItsAlgorithm) {
  std::vector<std::string> names = PlanningAlgorithmNames();
  EXPECT_EQ(ParsePlanningAlgorithm("lp"), PlanningAlgorithm::kLinearProgram);
  for (PlanningAlgorithm algorithm : kAlgorithms) {
    EXPECT_EQ(ParsePlanningAlgorithm(PlanningAlgorithmName(algorithm)),
              algorithm);
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::unique(names.begin(), names.end()), names.end())
      << "duplicate name";
}

TEST(PlanningAlgorithmNamesTest, UnknownNameListsTheValidOnes) {
  try {
    ParsePlanningAlgorithm("value_iteration");
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("'value_iteration'"));
    for (const std::string& name : PlanningAlgorithmNames()) {
      EXPECT_THAT(e.what(), HasSubstr(name));
    }
  }
}

// What a callback throws ends the run: how the Python module's Ctrl-C stops a
// solve.
struct Interrupted {};

// The Krylov evaluations of policy iteration (past 5000 states) and inexact
// policy iteration call on_iteration with change NaN every
// kKrylovPollIterations of their BiCGSTAB iterations: an interrupt waits for
// a few products by P_pi, not for an evaluation. The steps' own calls carry
// their change (NaN only for policy iteration's first), so more than one NaN
// call means polls, and a callback that throws at the first poll ends the
// run.
TEST(PlanningTest, KrylovEvaluationsPollTheCallback) {
  const Mdp mdp = BuildFrozenLake(RandomLakeMap(72, 72, 0.1, 1));
  ASSERT_GT(mdp.num_states(), 5000);
  for (const PlanningAlgorithm algorithm :
       {PlanningAlgorithm::kPolicyIteration,
        PlanningAlgorithm::kInexactPolicyIteration}) {
    SCOPED_TRACE(PlanningAlgorithmName(algorithm));
    PlanningOptions options = Options(algorithm, 0.999, 1e-9);
    int polls = 0;
    options.on_iteration = [&](int, double change) {
      if (std::isnan(change)) ++polls;
    };
    const PlanningResult result = Plan(mdp, options);
    ASSERT_TRUE(result.summary.converged()) << result.summary.message;
    EXPECT_GT(polls, 1);

    options.on_iteration = [](int, double change) {
      if (std::isnan(change)) throw Interrupted{};
    };
    EXPECT_THROW(Plan(mdp, options), Interrupted);
  }
}

}  // namespace
}  // namespace bellman

namespace bellman {
namespace {

TEST(PlanTest, LinearProgramNeedsABackend) {
  PlanningOptions options;
  options.algorithm = PlanningAlgorithm::kLinearProgram;
  EXPECT_THAT([&] { Plan(testing::Corridor(3), options); },
              ::testing::ThrowsMessage<InvalidInput>(
                  ::testing::HasSubstr("needs an LP backend")));
}

// ---------------------------------------------------------------------------------
// Near-ties: Q-values closer than the tie tolerance (1e-10) but not equal. Each
// model's answer is written beside it, and each is small enough to check by
// hand.

// State 0 moves to the terminal state 1 by either action; action 1 pays 1 +
// `gap`, action 0 pays 1. V*(0) = 1 + gap, and T V(0) = max(1, 1 + gap).
Mdp TwoRewardsToTheEnd(double gap) {
  MdpBuilder builder(2, 2);
  builder.AddTransition(0, 0, 1, 1.0, 1.0);
  builder.AddTransition(0, 1, 1, 1.0, 1.0 + gap);
  builder.SetTerminal(1);
  return std::move(builder).Build();
}

// Modified PI's stopping test must be that of the values it returns: here a
// greedy step that kept action 0 within the tie tolerance measured the
// residual |Q(0, 0) - V(0)| = 0 while the true one, |max_a Q - V(0)|, was
// 9e-11, and it claimed convergence at tolerance 1e-11.
TEST(ModifiedPolicyIterationTest, ConvergesOnlyWhereTheTrueResidualIsBelow) {
  constexpr double kGap = 9e-11;
  const Mdp mdp = TwoRewardsToTheEnd(kGap);
  const PlanningResult result = Plan(
      mdp, Options(PlanningAlgorithm::kModifiedPolicyIteration, 0.9, 1e-11));
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  const double true_residual =
      std::abs(std::max(1.0, 1.0 + kGap) - result.values[0]);
  EXPECT_LT(true_residual, 1e-11);
  EXPECT_LT(result.summary.bellman_residual, 1e-11);
  EXPECT_NEAR(result.values[0], 1.0 + kGap, 1e-15);
}

// State 0 either stays, paying c, or ends the run (to terminal 1), paying 1.
// At gamma 0.9 with c = 0.1 - x, x = 5e-11: V*(0) = 1 (ending); under V*,
// Q(0, stay) = c + 0.9 = 1 - x, within the tie tolerance of Q(0, end) = 1,
// while under staying's values (c / 0.1 = 1 - 10 x) ending is better by
// about 9 x, beyond it. A greedy step that started from action 0 and switched
// only beyond the tolerance alternated: stay (T_pi's sweeps pull V(0) down
// toward 1 - 10 x), end (V(0) = 1), stay, ..., its residual swinging between
// x and about 9 x, never below a tolerance of 1e-11.
TEST(ModifiedPolicyIterationTest, DoesNotAlternateBetweenNearTiedActions) {
  constexpr double kX = 5e-11;
  MdpBuilder builder(2, 2);
  builder.AddTransition(0, 0, 0, 1.0, 0.1 - kX);
  builder.AddTransition(0, 1, 1, 1.0, 1.0);
  builder.SetTerminal(1);
  const Mdp mdp = std::move(builder).Build();
  const PlanningResult result = Plan(
      mdp, Options(PlanningAlgorithm::kModifiedPolicyIteration, 0.9, 1e-11));
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  // From V = 0: the first step ends the run (1 > c), the second finds V(0) = 1
  // and residual 0.
  EXPECT_EQ(result.summary.iterations, 2);
  EXPECT_EQ(result.values[0], 1.0);
  // The returned policy is greedy with ties to the lowest action: staying,
  // worth c / 0.1 = 1 - 10 x, within its loss bound.
  EXPECT_LE(1.0 - (result.policy[0] == 0 ? (0.1 - kX) / 0.1 : 1.0),
            result.summary.policy_loss_bound);
}

// One state whose two actions stay, paying `reward` and `reward` + `gap`:
// V* = (reward + gap) / (1 - gamma), with action 1.
Mdp TwoSelfLoops(double reward, double gap) {
  MdpBuilder builder(1, 2);
  builder.AddTransition(0, 0, 0, 1.0, reward);
  builder.AddTransition(0, 1, 0, 1.0, reward + gap);
  return std::move(builder).Build();
}

// Two self-loops paying 0.01 and 0.01 + 5e-12, gamma 0.99: V* =
// 1 + 5e-10. From action 0, Q(0, 1) - Q(0, 0) = 5e-12 under V^0: real (far
// above what the exact evaluation and the rounding can put into it, about
// 2.4e-13 here) but below the tie tolerance. Policy iteration must take it;
// stopping at action 0 would leave an error of 5e-10.
TEST(PolicyIterationTest, TakesImprovementsBelowTheTieToleranceThatAreReal) {
  constexpr double kGap = 5e-12;
  constexpr double kGamma = 0.99;
  const Mdp mdp = TwoSelfLoops(0.01, kGap);
  const PlanningResult result =
      Plan(mdp, Options(PlanningAlgorithm::kPolicyIteration, kGamma, 1e-3));
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_EQ(result.policy[0], 1);
  const double v_star = (0.01 + kGap) / (1.0 - kGamma);
  // 1e-15: a few ulps of 1, each of the solve and of the closed form.
  EXPECT_NEAR(result.values[0], v_star, 1e-15);
  EXPECT_LE(std::abs(result.values[0] - v_star),
            result.summary.value_error_bound);
  EXPECT_LT(result.summary.value_error_bound, 1e-12);
}

// Exact ties that rounding splits: action 1 repeats action 0's transitions in
// the opposite order, so their Q-values agree up to the last few bits and
// either is optimal. A switch rule that took any computed improvement could
// flip between them forever; the certified threshold sees rounding, so policy
// iteration takes as many steps as on the model without the copies.
TEST(PolicyIterationTest, RoundingTiesDoNotMakeItCycle) {
  constexpr double kGamma = 0.999;
  const Mdp original = testing::RandomMdp(40, 2, 6, 0, 23);
  MdpBuilder builder(40, 4);
  for (int s = 0; s < 40; ++s) {
    for (int a = 0; a < 2; ++a) {
      const int64_t row = original.row(s, a);
      const int32_t begin = original.row_offsets()[row];
      const int32_t end = original.row_offsets()[row + 1];
      for (int32_t k = begin, back = end - 1; k < end; ++k, --back) {
        builder.AddTransition(s, 2 * a, original.next_states()[k],
                              original.probabilities()[k],
                              original.rewards()[k]);
        builder.AddTransition(s, 2 * a + 1, original.next_states()[back],
                              original.probabilities()[back],
                              original.rewards()[back]);
      }
    }
  }
  const Mdp doubled = std::move(builder).Build();
  const PlanningOptions options =
      Options(PlanningAlgorithm::kPolicyIteration, kGamma, 1e-3);
  const PlanningResult reference = Plan(original, options);
  const PlanningResult result = Plan(doubled, options);
  ASSERT_TRUE(reference.summary.converged());
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_LE(result.summary.iterations, reference.summary.iterations + 1);
  // Both within their bounds of the same V*.
  EXPECT_LE(
      MaxAbsDifference(result.values, reference.values),
      result.summary.value_error_bound + reference.summary.value_error_bound);
  EXPECT_LT(result.summary.value_error_bound, 1e-9);
}

// The policy loss bound must hold for the policy returned, which the greedy
// rule breaks ties for: two self-loops paying 1 and 1 + 5e-11 at gamma 0.99,
// V* = 100 + 5e-9, and at V* the actions are 5e-11 apart, a tie, so the
// policy is action 0, worth 100: a loss of 5e-9, although the residual of V
// is about 1e-13 and 2 eps / (1 - gamma) only 2e-11.
class TieBrokenPolicyTest : public ::testing::TestWithParam<PlanningAlgorithm> {
};

TEST_P(TieBrokenPolicyTest, PolicyLossBoundCoversTheActionTheTieChose) {
  constexpr double kGap = 5e-11;
  constexpr double kGamma = 0.99;
  const Mdp mdp = TwoSelfLoops(1.0, kGap);
  PlanningOptions options = Options(GetParam(), kGamma, 1e-13);
  options.max_iterations = 10000;
  const PlanningResult result = Plan(mdp, options);
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  const double v_star = (1.0 + kGap) / (1.0 - kGamma);
  const double v_pi =
      (result.policy[0] == 0 ? 1.0 : 1.0 + kGap) / (1.0 - kGamma);
  EXPECT_LE(std::abs(result.values[0] - v_star),
            result.summary.value_error_bound);
  EXPECT_LE(v_star - v_pi, result.summary.policy_loss_bound);
}

INSTANTIATE_TEST_SUITE_P(Algorithms, TieBrokenPolicyTest,
                         ::testing::ValuesIn(kAlgorithms),
                         [](const auto& info) {
                           return CamelName(info.param);
                         });

}  // namespace
}  // namespace bellman
