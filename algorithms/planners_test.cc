#include "bellman/algorithms/planners.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/backends/lp_registry.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/test_models.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using testing::MaxAbsDifference;
using testing::NamedModel;

// The oracle, sharing no code with any planner: value iteration straight from
// the definition on the dense export T[s][a][s'], to a sup-norm change of
// 1e-14, which leaves it within 1e-14 gamma / (1 - gamma) < 1e-12 of V* at
// gamma 0.9. A terminal state is a self-loop paying 0 in the export; an
// unavailable action is left out of the maximum.
std::vector<double> DenseOptimalValues(const Mdp& mdp, double gamma) {
  const DenseTransitions t = mdp.ToDense();
  const int S = t.num_states();
  std::vector<double> v(S, 0.0), next(S, 0.0);
  for (double change = 1.0; change >= 1e-14;) {
    change = 0.0;
    for (int s = 0; s < S; ++s) {
      double best = -std::numeric_limits<double>::infinity();
      for (int a = 0; a < t.num_actions(); ++a) {
        if (!mdp.is_available(s, a)) continue;
        double q = mdp.expected_reward(s, a);
        for (int n = 0; n < S; ++n) q += gamma * t(s, a, n) * v[n];
        best = std::max(best, q);
      }
      next[s] = best;
      change = std::max(change, std::abs(next[s] - v[s]));
    }
    v.swap(next);
  }
  return v;
}

std::vector<NamedModel> Models() {
  std::vector<NamedModel> models = testing::WorldModels();
  for (uint64_t seed : {1, 2}) {
    models.push_back({"random40_seed" + std::to_string(seed), [seed] {
                        return testing::RandomMdp(40, 4, 5, 3, seed);
                      }});
  }
  models.push_back({"random30_no_terminals",
                    [] { return testing::RandomMdp(30, 3, 4, 0, 11); }});
  models.push_back({"random40_masked",
                    [] { return testing::RandomMaskedMdp(40, 4, 5, 3, 5); }});
  return models;
}

// "value-iteration" -> "ValueIteration", for test names.
std::string CamelName(const std::string& kebab) {
  std::string name;
  bool upper = true;
  for (char c : kebab) {
    if (c == '-') {
      upper = true;
    } else {
      name += upper ? static_cast<char>(std::toupper(c)) : c;
      upper = false;
    }
  }
  return name;
}

// The planner, on the first LP backend compiled in if it needs one.
PlanningResult RunOnFirstBackend(const Planner& planner, const Mdp& mdp,
                                 const PlanningOptions& options) {
  std::unique_ptr<LpSolver> solver;
  PlannerLp lp;
  if (planner.needs_lp_solver) {
    solver = CreateLpSolver(AvailableLpBackends().front());
    lp.solver = solver.get();
  }
  return RunPlanner(planner, mdp, options, lp);
}

class EveryPlannerTest
    : public ::testing::TestWithParam<std::tuple<NamedModel, Planner>> {};

// Each planner's answer is checked against the oracle through the law every
// planner's summary states: |V - V*| <= residual / (1 - gamma), with the
// residual itself bounded (1e-4 / (1 - gamma) admits an LP backend's 1e-6
// feasibility tolerance; the iterative planners at tolerance 1e-13 stay near
// 1e-12). 1e-11 covers the oracle's own error.
TEST_P(EveryPlannerTest, FindsVStarWithinItsOwnBound) {
  const auto& [model, planner] = GetParam();
  const Mdp mdp = model.build();
  PlanningOptions options;
  options.gamma = 0.9;
  options.tolerance = 1e-13;
  const PlanningResult result = RunOnFirstBackend(planner, mdp, options);
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  EXPECT_EQ(result.summary.algorithm, planner.name);
  ASSERT_EQ(result.values.size(), static_cast<size_t>(mdp.num_states()));
  ASSERT_EQ(result.policy.size(), static_cast<size_t>(mdp.num_states()));
  for (int s = 0; s < mdp.num_states(); ++s) {
    EXPECT_TRUE(mdp.is_available(s, result.policy[s])) << "state " << s;
  }

  const std::vector<double> v_star = DenseOptimalValues(mdp, options.gamma);
  EXPECT_LT(result.summary.value_error_bound, 1e-3);
  EXPECT_LE(MaxAbsDifference(result.values, v_star),
            result.summary.value_error_bound + 1e-11);
  // The policy's own value is within the policy loss bound of V*.
  const std::vector<double> v_pi =
      EvaluatePolicyExact(mdp, result.policy, options.gamma).values;
  EXPECT_LE(MaxAbsDifference(v_pi, v_star),
            result.summary.policy_loss_bound + 1e-11);
}

// The planners of V*; the other criteria are tested in their own files.
std::vector<Planner> DiscountedPlanners() {
  std::vector<Planner> planners;
  for (const Planner& planner : Planners()) {
    if (planner.criterion == PlanningCriterion::kDiscounted) {
      planners.push_back(planner);
    }
  }
  return planners;
}

INSTANTIATE_TEST_SUITE_P(
    Registry, EveryPlannerTest,
    ::testing::Combine(::testing::ValuesIn(Models()),
                       ::testing::ValuesIn(DiscountedPlanners())),
    [](const auto& info) {
      return std::get<0>(info.param).name + "_" +
             CamelName(std::get<1>(info.param).name);
    });

// ---------------------------------------------------------------------------------
// Every planner against an exact V*, at discounts up to 0.999, with and
// without --epsilon, for each thread count.

// The reference, sharing no code with any planner: Howard's policy iteration
// on the dense export in long double, each policy solved by Gaussian
// elimination with partial pivoting, a state switching only for a gain above
// 1e-14 (far above the long double rounding of these sums, below 1e-15 for
// |V| <= 1000), so that it cannot cycle. Its own error is at most its residual
// r over 1 - gamma, returned beside it with 1e-15 for the rounding of r.
struct ExactSolution {
  std::vector<long double> values;
  double error_bound = 0.0;
};

std::vector<long double> DenseQ(const Mdp& mdp, const DenseTransitions& t,
                                const std::vector<long double>& v,
                                long double gamma, int s) {
  std::vector<long double> q(t.num_actions());
  for (int a = 0; a < t.num_actions(); ++a) {
    long double expected_next = 0.0L;
    for (int n = 0; n < t.num_states(); ++n) expected_next += t(s, a, n) * v[n];
    q[a] = mdp.is_available(s, a)
               ? mdp.expected_reward(s, a) + gamma * expected_next
               : -std::numeric_limits<long double>::infinity();
  }
  return q;
}

// V^pi from (I - gamma P_pi) V = r_pi.
std::vector<long double> DenseEvaluate(const Mdp& mdp,
                                       const DenseTransitions& t,
                                       const DeterministicPolicy& policy,
                                       long double gamma) {
  const int S = t.num_states();
  std::vector<std::vector<long double>> a(S, std::vector<long double>(S + 1));
  for (int s = 0; s < S; ++s) {
    for (int n = 0; n < S; ++n) {
      a[s][n] = (s == n ? 1.0L : 0.0L) - gamma * t(s, policy[s], n);
    }
    a[s][S] = mdp.expected_reward(s, policy[s]);
  }
  for (int col = 0; col < S; ++col) {
    int pivot = col;
    for (int row = col + 1; row < S; ++row) {
      if (std::abs(a[row][col]) > std::abs(a[pivot][col])) pivot = row;
    }
    std::swap(a[col], a[pivot]);
    for (int row = col + 1; row < S; ++row) {
      const long double factor = a[row][col] / a[col][col];
      if (factor == 0.0L) continue;
      for (int k = col; k <= S; ++k) a[row][k] -= factor * a[col][k];
    }
  }
  std::vector<long double> v(S);
  for (int row = S - 1; row >= 0; --row) {
    long double sum = a[row][S];
    for (int k = row + 1; k < S; ++k) sum -= a[row][k] * v[k];
    v[row] = sum / a[row][row];
  }
  return v;
}

ExactSolution ExactOptimalValues(const Mdp& mdp, double gamma) {
  const DenseTransitions t = mdp.ToDense();
  DeterministicPolicy policy(t.num_states(), 0);
  for (int s = 0; s < t.num_states(); ++s) {
    while (!mdp.is_available(s, policy[s])) ++policy[s];
  }
  ExactSolution exact;
  for (bool switched = true; switched;) {
    exact.values = DenseEvaluate(mdp, t, policy, gamma);
    switched = false;
    for (int s = 0; s < t.num_states(); ++s) {
      const std::vector<long double> q = DenseQ(mdp, t, exact.values, gamma, s);
      for (int a = 0; a < t.num_actions(); ++a) {
        if (q[a] > q[policy[s]] + 1e-14L) {
          policy[s] = a;
          switched = true;
        }
      }
    }
  }
  long double residual = 0.0L;
  for (int s = 0; s < t.num_states(); ++s) {
    const std::vector<long double> q = DenseQ(mdp, t, exact.values, gamma, s);
    residual = std::max(
        residual,
        std::abs(*std::max_element(q.begin(), q.end()) - exact.values[s]));
  }
  exact.error_bound = static_cast<double>(residual + 1e-15L) / (1.0 - gamma);
  return exact;
}

// Computed once per model and discount for all the planners.
const ExactSolution& CachedExactOptimalValues(const NamedModel& model,
                                              const Mdp& mdp, double gamma) {
  static std::map<std::pair<std::string, double>, ExactSolution> cache;
  const auto key = std::make_pair(model.name, gamma);
  auto found = cache.find(key);
  if (found == cache.end()) {
    found = cache.emplace(key, ExactOptimalValues(mdp, gamma)).first;
  }
  return found->second;
}

double MaxAbsDifference(const std::vector<double>& v,
                        const std::vector<long double>& exact) {
  long double largest = 0.0L;
  for (size_t s = 0; s < v.size(); ++s) {
    largest = std::max(largest, std::abs(v[s] - exact[s]));
  }
  return static_cast<double>(largest);
}

std::vector<NamedModel> CertifiedModels() {
  return {
      {"random40", [] { return testing::RandomMdp(40, 4, 5, 3, 1); }},
      {"random30_no_terminals",
       [] { return testing::RandomMdp(30, 3, 4, 0, 11); }},
      {"lake16", [] { return BuildFrozenLake(RandomLakeMap(16, 16, 0.2, 7)); }},
      {"random40_masked",
       [] { return testing::RandomMaskedMdp(40, 4, 5, 3, 5); }},
  };
}

using CertifiedCase = std::tuple<NamedModel, Planner, double, double, int>;

class CertifiedBoundTest : public ::testing::TestWithParam<CertifiedCase> {};

// Whatever stopped it, a planner's values are within its value error bound
// of V* and its policy's values within its policy loss bound, up to the
// reference's own error; with an epsilon a converged run certifies at most
// epsilon, and a planner whose tolerance is a Bellman residual has, when it
// converges, a true residual below it. The iterative planners also certify
// something useful: 1e-5 at gamma 0.999 is 100 times the tolerance rule's
// 1e-10 / (1 - gamma).
TEST_P(CertifiedBoundTest, AnswerIsWithinItsCertifiedBoundOfExactVStar) {
  const auto& [model, planner, gamma, epsilon, threads] = GetParam();
  const Mdp mdp = model.build();
  PlanningOptions options;
  options.gamma = gamma;
  options.tolerance = 1e-10;
  options.epsilon = epsilon;
  options.threads = threads;
  options.max_iterations = 100000;
  const PlanningResult result = RunOnFirstBackend(planner, mdp, options);
  const Summary& summary = result.summary;
  if (planner.epsilon_checks_answer_only && epsilon > 0.0 &&
      summary.termination == Termination::kFailed) {
    EXPECT_THAT(summary.message, HasSubstr("above epsilon"));
    return;
  }
  ASSERT_TRUE(summary.answered()) << summary.message;
  const ExactSolution& exact = CachedExactOptimalValues(model, mdp, gamma);
  EXPECT_LE(MaxAbsDifference(result.values, exact.values),
            summary.value_error_bound + exact.error_bound);
  const std::vector<long double> v_pi =
      DenseEvaluate(mdp, mdp.ToDense(), result.policy, gamma);
  long double policy_loss = 0.0L;
  for (size_t s = 0; s < v_pi.size(); ++s) {
    policy_loss = std::max(policy_loss, exact.values[s] - v_pi[s]);
  }
  EXPECT_LE(static_cast<double>(policy_loss),
            summary.policy_loss_bound + exact.error_bound);
  if (epsilon > 0.0 && summary.converged()) {
    EXPECT_LE(summary.value_error_bound, epsilon);
  }
  if (epsilon == 0.0 && summary.converged() && planner.tolerance_meaning &&
      std::string(planner.tolerance_meaning) == "Bellman residual") {
    EXPECT_LT(summary.bellman_residual, options.tolerance);
  }
  if (!planner.needs_lp_solver) {
    EXPECT_TRUE(summary.converged()) << summary.message;
    EXPECT_LT(summary.value_error_bound, 1e-5);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Registry, CertifiedBoundTest,
    ::testing::Combine(::testing::ValuesIn(CertifiedModels()),
                       ::testing::ValuesIn(DiscountedPlanners()),
                       ::testing::Values(0.9, 0.99, 0.999),
                       ::testing::Values(0.0, 1e-8), ::testing::Values(1, 2)),
    [](const auto& info) {
      const double gamma = std::get<2>(info.param);
      return std::get<0>(info.param).name + "_" +
             CamelName(std::get<1>(info.param).name) + "_gamma" +
             std::to_string(std::lround(gamma * 1000)) +
             (std::get<3>(info.param) > 0.0 ? "_epsilon" : "_tolerance") +
             "_threads" + std::to_string(std::get<4>(info.param));
    });

// ---------------------------------------------------------------------------------
// Action sets: the best action overall is not available everywhere.

// Three states and a terminal goal (3); actions "step" (0), "wait" (1) and
// "leap" (2). Every reward is a cost except where the leap is concerned: it
// reaches the goal at once for the least cost, 0.5, better than anything
// else, but only state 2 may take it; state 1 has "step" alone. From 0: step
// costs 1 and reaches 1 (0.8) or stays (0.2); wait stays for 3. From 1: step
// reaches 2 for 1. From 2: step reaches the goal for 4, wait reaches 0 for 1.
// Every value is negative, so a planner that let an unavailable action (an
// empty row) count as worth 0 would take it.
Mdp LeapModel() {
  MdpBuilder builder(4, 3);
  builder.AddTransition(0, 0, 1, 0.8, -1.0);
  builder.AddTransition(0, 0, 0, 0.2, -1.0);
  builder.AddTransition(0, 1, 0, 1.0, -3.0);
  builder.SetUnavailable(0, 2);
  builder.AddTransition(1, 0, 2, 1.0, -1.0);
  builder.SetUnavailable(1, 1);
  builder.SetUnavailable(1, 2);
  builder.AddTransition(2, 0, 3, 1.0, -4.0);
  builder.AddTransition(2, 1, 0, 1.0, -1.0);
  builder.AddTransition(2, 2, 3, 1.0, -0.5);
  builder.SetTerminal(3);
  return std::move(builder).Build();
}

// V* by brute force: every deterministic policy of available actions,
// evaluated by Gaussian elimination; the optimal policy is best in every
// state at once, so V* is the statewise maximum.
std::vector<long double> BruteForceOptimalValues(const Mdp& mdp, double gamma) {
  const DenseTransitions t = mdp.ToDense();
  const int S = mdp.num_states();
  std::vector<std::vector<int>> choices(S);
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      if (mdp.is_available(s, a)) choices[s].push_back(a);
    }
  }
  std::vector<long double> best(S, -std::numeric_limits<long double>::max());
  std::vector<size_t> digit(S, 0);
  DeterministicPolicy policy(S);
  for (int s = 0; s < S;) {
    for (int u = 0; u < S; ++u) policy[u] = choices[u][digit[u]];
    const std::vector<long double> v = DenseEvaluate(mdp, t, policy, gamma);
    for (int u = 0; u < S; ++u) best[u] = std::max(best[u], v[u]);
    for (s = 0; s < S; ++s) {
      if (++digit[s] < choices[s].size()) break;
      digit[s] = 0;
    }
  }
  return best;
}

class UnavailableActionTest : public ::testing::TestWithParam<Planner> {};

// The brute force above is the oracle (and a hand computation beside it). In
// state 2 the leap is the answer.
TEST_P(UnavailableActionTest, MatchesTheBruteForceOverAvailablePolicies) {
  const Planner& planner = GetParam();
  const Mdp mdp = LeapModel();
  PlanningOptions options;
  options.gamma = 0.9;
  options.tolerance = 1e-13;
  const PlanningResult result = RunOnFirstBackend(planner, mdp, options);
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  const std::vector<long double> v_star =
      BruteForceOptimalValues(mdp, options.gamma);
  EXPECT_LE(MaxAbsDifference(result.values, v_star), 1e-9);
  EXPECT_EQ(result.policy[0], 0);
  EXPECT_EQ(result.policy[1], 0);
  EXPECT_EQ(result.policy[2], 2);
  // By hand: V(2) = -0.5, V(1) = -1 - 0.45, and V(0) from
  // V(0) = -1 + 0.9 (0.8 V(1) + 0.2 V(0)).
  EXPECT_NEAR(result.values[2], -0.5, 1e-9);
  EXPECT_NEAR(result.values[1], -1.45, 1e-9);
  EXPECT_NEAR(result.values[0], (-1.0 - 0.72 * 1.45) / 0.82, 1e-9);
}

// The law "unavailable = reward -infinity": a model whose unavailable
// actions are instead available self-loops paying -1e6 (worse than any
// policy avoiding them, whose values are at most 40 in size at gamma 0.9)
// has the same V* and the same optimal policy.
TEST_P(UnavailableActionTest, AgreesWithAHugePenaltyInsteadOfTheMask) {
  const Planner& planner = GetParam();
  for (const uint64_t seed : {5, 6, 7}) {
    const Mdp masked = testing::RandomMaskedMdp(30, 4, 4, 2, seed);
    const Mdp penalised = testing::PenalisedInsteadOfMasked(masked, -1e6);
    ASSERT_FALSE(penalised.has_unavailable_actions());
    PlanningOptions options;
    options.gamma = 0.9;
    options.tolerance = 1e-12;
    const PlanningResult a = RunOnFirstBackend(planner, masked, options);
    const PlanningResult b = RunOnFirstBackend(planner, penalised, options);
    ASSERT_TRUE(a.summary.converged()) << a.summary.message;
    ASSERT_TRUE(b.summary.converged()) << b.summary.message;
    // Both within 1e-9 of V* (their bounds at this tolerance; the LP's
    // feasibility tolerance is relative to the penalty, hence 1e-6 there).
    EXPECT_LE(MaxAbsDifference(a.values, b.values),
              planner.needs_lp_solver ? 1e-3 : 1e-8)
        << "seed " << seed;
    EXPECT_EQ(a.policy, b.policy) << "seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, UnavailableActionTest,
                         ::testing::ValuesIn(DiscountedPlanners()),
                         [](const auto& info) {
                           return CamelName(info.param.name);
                         });

TEST(PlannerRegistryTest, NamesAreUniqueKebabCaseAndFoundAgain) {
  std::set<std::string> seen;
  for (const Planner& planner : Planners()) {
    const std::string name = planner.name;
    EXPECT_TRUE(seen.insert(name).second) << name;
    EXPECT_TRUE(std::all_of(name.begin(), name.end(), [](char c) {
      return std::islower(static_cast<unsigned char>(c)) || c == '-';
    })) << name;
    EXPECT_EQ(&FindPlanner(name), &planner);
    // One line of --help beside the longest name.
    EXPECT_GT(std::string(planner.description).size(), 0u) << name;
    EXPECT_LE(std::string(planner.description).size(), 50u) << name;
    EXPECT_NE(std::string(planner.iteration_unit), "");
  }
}

TEST(PlannerRegistryTest, AnUnknownNameListsEveryPlanner) {
  try {
    FindPlanner("simulated-annealing");
    FAIL() << "no exception";
  } catch (const InvalidInput& error) {
    EXPECT_THAT(error.what(), HasSubstr("unknown algorithm "
                                        "'simulated-annealing'; available: "));
    for (const Planner& planner : Planners()) {
      EXPECT_THAT(error.what(), HasSubstr(planner.name));
    }
  }
}

TEST(PlannerRegistryTest, AnLpPlannerWithoutASolverIsRefused) {
  const Mdp mdp = testing::RandomMdp(5, 2, 2, 1, 3);
  for (const Planner& planner : Planners()) {
    if (!planner.needs_lp_solver) continue;
    EXPECT_THROW(RunPlanner(planner, mdp, PlanningOptions()), InvalidInput)
        << planner.name;
  }
}

}  // namespace
}  // namespace bellman
