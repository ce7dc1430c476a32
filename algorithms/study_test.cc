#include "bellman/algorithms/study.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bellman/backends/lp_registry.h"
#include "bellman/mdp/base/error.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// The oracles below share no code with the study: dense matrices from
// Mdp::ToDense and Gaussian elimination with partial pivoting, which on
// these 16-state systems (condition number below 1e3 at gamma 0.9) is exact
// to 1e-12.
std::vector<double> SolveDense(std::vector<double> a, std::vector<double> b) {
  const int n = static_cast<int>(b.size());
  for (int col = 0; col < n; ++col) {
    int pivot = col;
    for (int row = col + 1; row < n; ++row) {
      if (std::abs(a[row * n + col]) > std::abs(a[pivot * n + col])) {
        pivot = row;
      }
    }
    for (int k = 0; k < n; ++k) std::swap(a[col * n + k], a[pivot * n + k]);
    std::swap(b[col], b[pivot]);
    for (int row = col + 1; row < n; ++row) {
      const double factor = a[row * n + col] / a[col * n + col];
      for (int k = col; k < n; ++k) a[row * n + k] -= factor * a[col * n + k];
      b[row] -= factor * b[col];
    }
  }
  std::vector<double> x(n);
  for (int row = n - 1; row >= 0; --row) {
    double sum = b[row];
    for (int k = row + 1; k < n; ++k) sum -= a[row * n + k] * x[k];
    x[row] = sum / a[row * n + row];
  }
  return x;
}

// Q(s, a) = r(s, a) + gamma sum_s' P(s'|s, a) V(s'), rewards on arrival;
// terminal states are worth 0.
double Q(const Mdp& mdp, const DenseTransitions& p, std::span<const double> v,
         double gamma, int s, int a) {
  double q = mdp.expected_reward(s, a);
  for (int next = 0; next < mdp.num_states(); ++next) {
    q += gamma * p(s, a, next) * v[next];
  }
  return q;
}

// V^pi by (I - gamma P_pi) V = r_pi, with V = 0 on terminal states.
std::vector<double> ExactValues(const Mdp& mdp,
                                const DeterministicPolicy& policy,
                                double gamma) {
  const int n = mdp.num_states();
  const DenseTransitions p = mdp.ToDense();
  std::vector<double> a(n * n, 0.0);
  std::vector<double> b(n, 0.0);
  for (int s = 0; s < n; ++s) {
    a[s * n + s] = 1.0;
    if (mdp.is_terminal(s)) continue;
    b[s] = mdp.expected_reward(s, policy[s]);
    for (int next = 0; next < n; ++next) {
      a[s * n + next] -= gamma * p(s, policy[s], next);
    }
  }
  return SolveDense(std::move(a), std::move(b));
}

double SupDistance(std::span<const double> a, std::span<const double> b) {
  double distance = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    distance = std::max(distance, std::abs(a[i] - b[i]));
  }
  return distance;
}

struct Lake {
  std::string name;
  FrozenLakeDynamics dynamics;
};

// Short training: the study's policy-gradient stage is checked for its
// bookkeeping and its law (no policy beats the optimum), not for how close
// it climbs.
constexpr int kTrainingSteps = 60;

class StudyTest : public ::testing::TestWithParam<Lake> {
 protected:
  void SetUp() override {
    mdp_ = std::make_unique<Mdp>(
        BuildFrozenLake(FrozenLake4x4Map(), GetParam().dynamics));
    for (const std::string& name : AvailableLpBackends()) {
      backends_.push_back(CreateLpSolver(name));
      solvers_.push_back(backends_.back().get());
    }
    options_.pg_iterations = kTrainingSteps;
  }
  StudyResult Run() const { return RunStudy(*mdp_, options_, solvers_); }
  // The study at options_' defaults, run once per lake: the tests below read
  // different parts of it.
  const StudyResult& Shared() const {
    static std::map<std::string, StudyResult> studies;
    const auto [it, added] = studies.try_emplace(GetParam().name);
    if (added) it->second = Run();
    return it->second;
  }

  std::unique_ptr<Mdp> mdp_;
  std::vector<std::unique_ptr<LpSolver>> backends_;
  std::vector<const LpSolver*> solvers_;
  StudyOptions options_;
};

TEST_P(StudyTest, PlansVStarAsAnExactSolveDoes) {
  const Mdp& mdp = *mdp_;
  const StudyResult& study = Shared();
  const double gamma = options_.gamma;
  ASSERT_EQ(study.planning.results.size(), study.planning.planners.size());
  ASSERT_GE(study.planning.results.size(), 4u);
  const PlanningResult& pi =
      study.planning.Of(PlanningAlgorithm::kPolicyIteration);
  // Policy iteration's policy, evaluated exactly here, satisfies the
  // Bellman optimality equation: its values are V*.
  const std::vector<double> v_star = ExactValues(mdp, pi.policy, gamma);
  const DenseTransitions p = mdp.ToDense();
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_terminal(s)) continue;
    double best = -INFINITY;
    for (int a = 0; a < mdp.num_actions(); ++a) {
      best = std::max(best, Q(mdp, p, v_star, gamma, s, a));
    }
    EXPECT_NEAR(best, v_star[s], 1e-12) << "state " << s;
  }
  EXPECT_LT(SupDistance(pi.values, v_star), 1e-9);
  // Every planner's values are within its own a-posteriori bound of V*.
  for (const PlanningResult& result : study.planning.results) {
    EXPECT_TRUE(result.summary.converged()) << result.summary.algorithm;
    EXPECT_LE(SupDistance(result.values, v_star),
              result.summary.value_error_bound + 1e-12)
        << result.summary.algorithm;
  }
  // Agreement of VI's policy with PI's, counted here: states where VI's
  // action is within 1e-9 of the best Q under V*.
  const PlanningResult& vi =
      study.planning.Of(PlanningAlgorithm::kValueIteration);
  int non_terminal = 0;
  int within_ties = 0;
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_terminal(s)) continue;
    ++non_terminal;
    double best = -INFINITY;
    for (int a = 0; a < mdp.num_actions(); ++a) {
      best = std::max(best, Q(mdp, p, v_star, gamma, s, a));
    }
    within_ties += Q(mdp, p, v_star, gamma, s, vi.policy[s]) >= best - 1e-9;
  }
  EXPECT_DOUBLE_EQ(study.planning.vi_vs_pi.within_ties,
                   static_cast<double>(within_ties) / non_terminal);
}

TEST_P(StudyTest, ExpertIsOptimalUnderEachRecoveredReward) {
  const Mdp& mdp = *mdp_;
  const StudyResult& study = Shared();
  const StudyIrl& irl = study.irl;
  if (solvers_.empty()) GTEST_SKIP() << "no LP backend compiled in";
  ASSERT_EQ(irl.backends.size(), solvers_.size());
  ASSERT_TRUE(irl.failed.empty()) << irl.failed[0].result.summary.message;
  EXPECT_EQ(irl.expert,
            study.planning.Of(PlanningAlgorithm::kValueIteration).policy);
  // The LP's model: R(s) in every state, terminal states absorbing. The
  // expert's values there by a dense solve, and each alternative action's
  // Q-value beside its own.
  const int n = mdp.num_states();
  const DenseTransitions p = mdp.ToDense();  // terminal rows self-loops
  const double gamma = irl.options.gamma;
  for (const StudyIrlRun& run : irl.solved) {
    const std::vector<double>& reward = run.result.reward;
    ASSERT_EQ(static_cast<int>(reward.size()), n);
    std::vector<double> a(n * n, 0.0);
    for (int s = 0; s < n; ++s) {
      a[s * n + s] = 1.0;
      for (int next = 0; next < n; ++next) {
        a[s * n + next] -= gamma * p(s, irl.expert[s], next);
      }
    }
    const std::vector<double> v = SolveDense(a, reward);
    double least_advantage = INFINITY;
    for (int s = 0; s < n; ++s) {
      if (mdp.is_terminal(s)) continue;
      const auto q = [&](int action) {
        double sum = reward[s];
        for (int next = 0; next < n; ++next) {
          sum += gamma * p(s, action, next) * v[next];
        }
        return sum;
      };
      for (int action = 0; action < mdp.num_actions(); ++action) {
        if (action == irl.expert[s]) continue;
        least_advantage =
            std::min(least_advantage, q(irl.expert[s]) - q(action));
      }
    }
    // The study's reward has its round-off (|R| <= 1e-8) set to 0, which
    // moves a Q-value by at most 1e-8 n / (1 - gamma).
    EXPECT_GE(least_advantage, -1e-8 * n / (1.0 - gamma)) << run.backend;
    EXPECT_TRUE(run.result.expert_optimal) << run.backend;
    EXPECT_EQ(run.result.summary.termination, Termination::kConverged);
  }
}

TEST_P(StudyTest, WalksTheL1PathToTheZeroReward) {
  if (solvers_.empty()) GTEST_SKIP() << "no LP backend compiled in";
  const StudyResult& study = Shared();
  const StudyIrl& irl = study.irl;
  ASSERT_EQ(irl.path_outcome, StudyPathOutcome::kWalked) << irl.path_failure;
  EXPECT_EQ(irl.path_backend, solvers_.front()->name());
  ASSERT_EQ(irl.path.size(), 12u);
  EXPECT_EQ(irl.path.front().l1, 0.0);
  EXPECT_DOUBLE_EQ(irl.path.back().l1, 1.1 * irl.threshold.l1);
  // The objective is the maximum over R of functions that fall with l1: it
  // cannot rise along the path, and beyond the threshold R = 0 is the only
  // optimum. The LPs are optimal within the backends' 1e-7.
  for (size_t k = 1; k < irl.path.size(); ++k) {
    EXPECT_LE(irl.path[k].objective, irl.path[k - 1].objective + 1e-7);
  }
  EXPECT_NEAR(irl.path.back().objective, 0.0, 1e-7);
  EXPECT_NEAR(irl.path.back().reward_l1_norm, 0.0, 1e-6);
}

TEST_P(StudyTest, TdIsJudgedAgainstTheExactValuesOfTheExpert) {
  const Mdp& mdp = *mdp_;
  const StudyResult& study = Shared();
  const StudyTd& td = study.td;
  ASSERT_TRUE(td.skipped.empty());
  const std::vector<double> v_pi =
      ExactValues(mdp, study.irl.expert, options_.gamma);
  // Tabular: online TD, fitted TD and LSTD; the same three on the compact
  // features when there are any.
  ASSERT_EQ(td.runs.size(), td.compact ? 6u : 3u);
  for (const StudyTdRun& run : td.runs) {
    EXPECT_LT(SupDistance(run.assessment.exact_values, v_pi), 1e-9);
    EXPECT_NEAR(run.assessment.sup_error, SupDistance(run.result.values, v_pi),
                1e-9);
    EXPECT_TRUE(run.assessment.bound_holds) << run.method << run.features;
  }
  EXPECT_EQ(td.runs[0].features, "tabular");
  // LSTD with tabular features on every sampled state solves the sampled
  // model's Bellman equation; with 200000 samples over 16 states it is
  // within 0.05 of V^pi (the sampling error is about 1 / sqrt(12500)).
  EXPECT_LT(td.runs[2].assessment.sup_error, 0.05);
  ASSERT_EQ(td.error_curve.size(), 6u);
  EXPECT_EQ(td.error_curve.front().samples, 1000);
}

TEST_P(StudyTest, NoTrainedPolicyBeatsTheFiniteHorizonOptimum) {
  const Mdp& mdp = *mdp_;
  const StudyResult& study = Shared();
  const StudyPolicyGradient& pg = study.policy_gradient;
  const int horizon = pg.options.horizon;
  // J* by backward induction over the horizon, undiscounted.
  const DenseTransitions p = mdp.ToDense();
  std::vector<double> v(mdp.num_states(), 0.0);
  for (int t = 0; t < horizon; ++t) {
    std::vector<double> next(mdp.num_states(), 0.0);
    for (int s = 0; s < mdp.num_states(); ++s) {
      if (mdp.is_terminal(s)) continue;
      double best = -INFINITY;
      for (int a = 0; a < mdp.num_actions(); ++a) {
        best = std::max(best, Q(mdp, p, v, 1.0, s, a));
      }
      next[s] = best;
    }
    v = std::move(next);
  }
  double optimum = 0.0;
  for (int s = 0; s < mdp.num_states(); ++s) {
    optimum += mdp.start_distribution()[s] * v[s];
  }
  EXPECT_NEAR(pg.optimum, optimum, 1e-12);
  ASSERT_EQ(pg.training.size(), 3u);
  EXPECT_EQ(pg.training.back().estimator, GradientEstimator::kBaseline);
  for (const StudyTraining& run : pg.training) {
    EXPECT_EQ(run.result.summary.iterations, kTrainingSteps);
    EXPECT_LE(run.result.exact_objective, optimum + 1e-12);
    EXPECT_DOUBLE_EQ(run.gap, optimum - run.result.exact_objective);
  }
  ASSERT_EQ(pg.estimates.size(), 3u);
  EXPECT_EQ(pg.episodes, 1000);
}

TEST_P(StudyTest, ChecksSayWhatTheirNumbersSay) {
  const StudyResult& study = Shared();
  EXPECT_EQ(study.checks.size(), study.planning.results.size() +
                                     study.irl.solved.size() +
                                     study.td.runs.size());
  for (const StudyCheck& check : study.checks) {
    EXPECT_TRUE(check.passed) << check.name;
    EXPECT_FALSE(std::isnan(check.value)) << check.name;
  }
  for (const StudyTdRun& run : study.td.runs) {
    const auto found = std::find_if(
        study.checks.begin(), study.checks.end(), [&](const StudyCheck& c) {
          return c.name.starts_with(run.method + ", " + run.features + ":");
        });
    ASSERT_NE(found, study.checks.end());
    EXPECT_EQ(found->value, run.assessment.sup_error);
    EXPECT_EQ(found->limit, run.assessment.bound);
  }
}

TEST_P(StudyTest, SameSeedSameStudyAndStagesInOrder) {
  std::vector<std::string> started;
  std::vector<std::string> ended;
  std::vector<int> training_starts;
  options_.on_stage_start = [&](std::string_view stage) {
    started.emplace_back(stage);
  };
  options_.on_stage_end = [&](std::string_view stage, double seconds) {
    EXPECT_GE(seconds, 0.0);
    ended.emplace_back(stage);
  };
  options_.on_training = [&](int run, int runs, std::string_view, int steps,
                             int total) {
    EXPECT_EQ(runs, 3);
    EXPECT_EQ(total, kTrainingSteps);
    if (steps == 0) training_starts.push_back(run);
  };
  const StudyResult first = Run();
  EXPECT_THAT(started, ElementsAre(kStudyPlanning, kStudyIrl, kStudyTd,
                                   kStudyPolicyGradient));
  EXPECT_EQ(ended, started);
  EXPECT_THAT(training_starts, ElementsAre(1, 2, 3));
  ASSERT_EQ(first.stage_seconds.size(), 4u);
  EXPECT_EQ(first.stage_seconds[0].stage, kStudyPlanning);

  options_ = StudyOptions{};
  options_.pg_iterations = kTrainingSteps;
  const StudyResult second = Run();
  ASSERT_EQ(first.td.runs.size(), second.td.runs.size());
  for (size_t k = 0; k < first.td.runs.size(); ++k) {
    EXPECT_EQ(first.td.runs[k].result.values, second.td.runs[k].result.values);
  }
  for (size_t k = 0; k < first.policy_gradient.training.size(); ++k) {
    EXPECT_EQ(first.policy_gradient.training[k].result.theta_s_a,
              second.policy_gradient.training[k].result.theta_s_a);
  }
}

INSTANTIATE_TEST_SUITE_P(Lakes, StudyTest,
                         ::testing::Values(Lake{"course", {}},
                                           Lake{"gymnasium",
                                                {.success_probability = 1.0 /
                                                                        3.0,
                                                 .holes_terminal = true}}),
                         [](const auto& info) { return info.param.name; });

TEST(StudyOptionsTest, InvalidOptionsAreRefusedBeforeAnyWork) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  StudyOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.gamma = 1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("gamma must be in [0, 1)"));
  int stages = 0;
  options.on_stage_start = [&](std::string_view) { ++stages; };
  EXPECT_THROW(RunStudy(mdp, options, {}), InvalidInput);
  EXPECT_EQ(stages, 0);
  options.gamma = 0.9;
  options.pg_iterations = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("pg_iterations"));
}

TEST(StudyOptionsTest, WithoutSolversOrRoomTheIrlStageSaysSo) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  StudyOptions options;
  options.pg_iterations = 1;
  const StudyResult alone = RunStudy(mdp, options, {});
  EXPECT_TRUE(alone.irl.backends.empty());
  EXPECT_EQ(alone.irl.path_outcome, StudyPathOutcome::kNotRun);
  const std::vector<std::string> names = AvailableLpBackends();
  if (names.empty()) GTEST_SKIP() << "no LP backend compiled in";
  const std::unique_ptr<LpSolver> solver = CreateLpSolver(names.front());
  const LpSolver* solvers[] = {solver.get()};
  options.max_path_states = mdp.num_states() - 1;
  const StudyResult small = RunStudy(mdp, options, solvers);
  EXPECT_EQ(small.irl.solved.size(), 1u);
  EXPECT_EQ(small.irl.path_outcome, StudyPathOutcome::kTooLarge);
  EXPECT_TRUE(small.irl.path.empty());
}

}  // namespace
}  // namespace bellman
