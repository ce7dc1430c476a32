// Inverse RL (Ng & Russell 2000) for every LP backend compiled in.
//
// The oracle never touches the library's IRL code, CSR arrays or backups: it
// reads the model through its dense export T[s][a][s'] (the course skeleton's
// generateTransitionMatrices, terminal states as self-loops, which is the
// IRL's absorbing model) and uses Eigen's dense LU.
//
// Tolerances.
//  - kAdvantageTolerance = kIrlTolerance (1e-8): an action may beat the
//    expert's by at most this under a recovered R. The backends return
//    vertices feasible within 1e-7 relative, but far more exact than that: the
//    worst advantage we measured over this suite is -4e-12, the typical one
//    -1e-13. Real advantages are 0 (ties the LP created) or above 3e-3.
//  - kObjectiveTolerance = 1e-7 relative: the same LP (or the same optimum of
//    two LPs) solved by two backends or formulations. Measured differences
//    are 3e-12 relative and below; the entries below 1e-10 of their row's
//    largest that the dense rows drop could move it by about 1e-10.
//  - The single-action-inverse bug is shown by an advantage above 1e-3, far
//    above both.

#include "bellman/algorithms/lp/irl.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/backends/lp_registry.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;

constexpr double kAdvantageTolerance = kIrlTolerance;
constexpr double kObjectiveTolerance = 1e-7;

// The course's expert: value iteration at the course's defaults, greedy.
DeterministicPolicy CourseExpert(const Mdp& mdp, double gamma = 0.9) {
  PlanningOptions options;
  options.gamma = gamma;
  return Plan(mdp, options).policy;
}

// The IRL quantities of a reward, straight from the definitions on dense
// matrices.
class DenseOracle {
 public:
  DenseOracle(const Mdp& mdp, const DeterministicPolicy& expert, double gamma)
      : mdp_(mdp), expert_(expert), gamma_(gamma), t_(mdp.ToDense()) {}

  // Row s of P_a, or of P_pi with a = -1.
  Eigen::RowVectorXd Row(int s, int a) const {
    const int S = mdp_.num_states();
    Eigen::RowVectorXd row(S);
    for (int next = 0; next < S; ++next) {
      row[next] = t_(s, a < 0 ? expert_[s] : a, next);
    }
    return row;
  }

  Eigen::MatrixXd PolicyMatrix() const {
    const int S = mdp_.num_states();
    Eigen::MatrixXd p(S, S);
    for (int s = 0; s < S; ++s) p.row(s) = Row(s, -1);
    return p;
  }

  // V = (I - gamma P_pi)^-1 R.
  Eigen::VectorXd Values(const std::vector<double>& reward) const {
    const int S = mdp_.num_states();
    const Eigen::MatrixXd m =
        Eigen::MatrixXd::Identity(S, S) - gamma_ * PolicyMatrix();
    return m.partialPivLu().solve(
        Eigen::Map<const Eigen::VectorXd>(reward.data(), S));
  }

  // max over non-terminal s and available a of Q(s, a) - Q(s, pi(s)), where
  // Q(s, a) = R(s) + gamma P_a(s) V: how much the best deviation gains.
  double LargestGain(const std::vector<double>& reward) const {
    const Eigen::VectorXd v = Values(reward);
    double gain = -std::numeric_limits<double>::infinity();
    for (int s = 0; s < mdp_.num_states(); ++s) {
      if (mdp_.is_terminal(s)) continue;
      const double own = Row(s, -1).dot(v);
      for (int a = 0; a < mdp_.num_actions(); ++a) {
        if (a != expert_[s] && mdp_.is_available(s, a))
          gain = std::max(gain, gamma_ * (Row(s, a).dot(v) - own));
      }
    }
    return gain;
  }

  // sum_s min_{a != pi(s)} (P_pi(s) - P_a(s)) V - l1 ||R||_1, a over the
  // available actions; a state with no alternative adds nothing.
  double Objective(const std::vector<double>& reward, double l1) const {
    const Eigen::VectorXd v = Values(reward);
    double objective = 0.0;
    for (int s = 0; s < mdp_.num_states(); ++s) {
      if (mdp_.is_terminal(s)) continue;
      double least = std::numeric_limits<double>::infinity();
      for (int a = 0; a < mdp_.num_actions(); ++a) {
        if (a != expert_[s] && mdp_.is_available(s, a)) {
          least = std::min(least, (Row(s, -1) - Row(s, a)).dot(v));
        }
      }
      if (std::isfinite(least)) objective += least;
    }
    for (const double r : reward) objective -= l1 * std::abs(r);
    return objective;
  }

 private:
  const Mdp& mdp_;
  const DeterministicPolicy& expert_;
  double gamma_;
  DenseTransitions t_;
};

double RelativeDifference(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

struct NamedWorld {
  std::string name;
  std::function<Mdp()> build;
};

std::vector<NamedWorld> Worlds() {
  return {
      {"frozenlake8x8", [] { return BuildFrozenLake(FrozenLake8x8Map()); }},
      {"frozenlake4x4", [] { return BuildFrozenLake(FrozenLake4x4Map()); }},
      {"random_lake_7x7",
       [] { return BuildFrozenLake(RandomLakeMap(7, 7, 0.2, 2)); }},
      // Action sets: the best action is unavailable in half the states, and
      // some states have one action left (no alternative, no constraint).
      {"random_masked_12",
       [] { return testing::RandomMaskedMdp(12, 3, 3, 2, 3); }},
  };
}

constexpr IrlFormulation kFormulations[] = {IrlFormulation::kDense,
                                            IrlFormulation::kSparse};

// ---------------------------------------------------------------------------
// Per backend, world, formulation and l1.

using IrlParam = std::tuple<std::string, NamedWorld, IrlFormulation, double>;

class IrlTest : public ::testing::TestWithParam<IrlParam> {
 protected:
  void SetUp() override {
    solver_ = CreateLpSolver(std::get<0>(GetParam()));
    options_.formulation = std::get<2>(GetParam());
    options_.l1 = std::get<3>(GetParam());
  }
  std::unique_ptr<LpSolver> solver_;
  IrlOptions options_;
};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(IrlTest);

TEST_P(IrlTest, ExpertIsOptimalUnderTheRecoveredReward) {
  const Mdp mdp = std::get<1>(GetParam()).build();
  const DeterministicPolicy expert = CourseExpert(mdp);
  const IrlResult result = SolveIrl(mdp, expert, options_, *solver_);
  ASSERT_TRUE(result.solved()) << result.summary.message;
  EXPECT_EQ(result.formulation, options_.formulation);
  ASSERT_EQ(static_cast<int>(result.reward.size()), mdp.num_states());
  for (const double r : result.reward) {
    EXPECT_LE(std::abs(r), options_.rmax * (1.0 + 1e-9));
  }
  const DenseOracle oracle(mdp, expert, options_.gamma);
  EXPECT_LE(oracle.LargestGain(result.reward), kAdvantageTolerance);
  EXPECT_TRUE(result.expert_optimal);
  EXPECT_NEAR(result.min_advantage, -oracle.LargestGain(result.reward), 1e-9);
  // The LP's objective is the objective of the R it returns.
  EXPECT_LT(RelativeDifference(result.objective,
                               oracle.Objective(result.reward, options_.l1)),
            kObjectiveTolerance);
  EXPECT_GE(result.objective, -kObjectiveTolerance);

  // Re-planned in the LP's own model, the expert's action is always among the
  // greedy ones.
  const IrlReplanning replanning =
      ReplanOnReward(mdp, expert, result.reward, options_);
  EXPECT_TRUE(replanning.lp_model.plan.summary.converged());
  EXPECT_EQ(replanning.lp_model.agreement.within_ties, 1.0);
  EXPECT_LE(replanning.lp_model.agreement.exact,
            replanning.lp_model.agreement.within_ties);
}

TEST_P(IrlTest, RewardScalesLinearlyWithRmax) {
  const Mdp mdp = std::get<1>(GetParam()).build();
  const DeterministicPolicy expert = CourseExpert(mdp);
  const IrlResult unit = SolveIrl(mdp, expert, options_, *solver_);
  IrlOptions scaled_options = options_;
  scaled_options.rmax = 2.5;
  const IrlResult scaled = SolveIrl(mdp, expert, scaled_options, *solver_);
  ASSERT_TRUE(unit.solved() && scaled.solved());
  // The LP is homogeneous in (R, m): scaling rmax scales the optimum, and
  // R(2.5) / 2.5 is an optimum for rmax 1 (the argmax need not be unique, so
  // it is compared by its objective, not entry by entry).
  EXPECT_LT(RelativeDifference(scaled.objective, 2.5 * unit.objective),
            kObjectiveTolerance);
  std::vector<double> shrunk = scaled.reward;
  for (double& r : shrunk) r /= 2.5;
  const DenseOracle oracle(mdp, expert, options_.gamma);
  EXPECT_LT(
      RelativeDifference(oracle.Objective(shrunk, options_.l1), unit.objective),
      kObjectiveTolerance);
}

std::vector<IrlParam> IrlParams() {
  std::vector<IrlParam> params;
  for (const std::string& backend : AvailableLpBackends()) {
    for (const NamedWorld& world : Worlds()) {
      for (const IrlFormulation formulation : kFormulations) {
        for (const double l1 : {0.0, 0.5}) {
          params.emplace_back(backend, world, formulation, l1);
        }
      }
    }
  }
  return params;
}

INSTANTIATE_TEST_SUITE_P(AllBackends, IrlTest, ::testing::ValuesIn(IrlParams()),
                         [](const ::testing::TestParamInfo<IrlParam>& info) {
                           std::string name =
                               std::get<0>(info.param) + "_" +
                               std::get<1>(info.param).name + "_" +
                               IrlFormulationName(std::get<2>(info.param)) +
                               "_l1_" +
                               internal::FormatNumber(std::get<3>(info.param));
                           std::replace(name.begin(), name.end(), '.', '_');
                           return name;
                         });

// ---------------------------------------------------------------------------
// Per backend.

class IrlBackendTest : public ::testing::TestWithParam<std::string> {
 protected:
  // Both formulations solve, keep the expert optimal, and reach one optimum.
  void ExpectFormulationsAgree(const std::string& world, const Mdp& mdp,
                               double l1) {
    const DeterministicPolicy expert = CourseExpert(mdp);
    IrlOptions options;
    options.l1 = l1;
    options.formulation = IrlFormulation::kDense;
    const IrlResult dense = SolveIrl(mdp, expert, options, *solver_);
    options.formulation = IrlFormulation::kSparse;
    const IrlResult sparse = SolveIrl(mdp, expert, options, *solver_);
    ASSERT_TRUE(dense.solved() && sparse.solved())
        << world << " l1 " << l1 << ": " << dense.summary.message << " / "
        << sparse.summary.message;
    EXPECT_TRUE(dense.expert_optimal && sparse.expert_optimal)
        << world << " l1 " << l1;
    EXPECT_LT(RelativeDifference(dense.objective, sparse.objective),
              kObjectiveTolerance)
        << world << " l1 " << l1 << ": " << dense.objective << " vs "
        << sparse.objective;
  }

  std::unique_ptr<LpSolver> solver_ = CreateLpSolver(GetParam());
};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(IrlBackendTest);

TEST_P(IrlBackendTest, DenseAndSparseFormulationsReachTheSameOptimum) {
  for (const NamedWorld& world : Worlds()) {
    const Mdp mdp = world.build();
    for (const double l1 : {0.0, 0.25, 0.5, 1.0}) {
      ExpectFormulationsAgree(world.name, mdp, l1);
    }
  }
}

// Gymnasium's slip: the intended move 1/3 = 0.3333333333333333, each side
// (1 - 1/3) / 2 = 0.33333333333333337, one ulp apart, so two actions that
// reach a cell with the same chance differ by round-off alone. The two
// formulations build their rows differently (dense through the inverse,
// sparse on value columns) and must still reach one optimum with the expert
// optimal, on every backend.
TEST_P(IrlBackendTest, SlipsOfOneThirdOneUlpApartSolve) {
  FrozenLakeDynamics dynamics;
  dynamics.success_probability = 1.0 / 3.0;
  ASSERT_NE(dynamics.success_probability,
            (1.0 - dynamics.success_probability) / 2.0);
  ExpectFormulationsAgree("4x4 at 1/3",
                          BuildFrozenLake(FrozenLake4x4Map(), dynamics), 0.5);
  ExpectFormulationsAgree("8x8 at 1/3",
                          BuildFrozenLake(FrozenLake8x8Map(), dynamics), 0.5);
}

TEST_P(IrlBackendTest, ObjectiveDoesNotIncreaseWithL1) {
  const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  const DeterministicPolicy expert = CourseExpert(mdp);
  IrlOptions options;
  double previous = std::numeric_limits<double>::infinity();
  for (double l1 = 0.0; l1 <= 2.0; l1 += 0.25) {
    options.l1 = l1;
    const IrlResult result = SolveIrl(mdp, expert, options, *solver_);
    ASSERT_TRUE(result.solved()) << result.summary.message;
    // The feasible set does not depend on l1 and the objective is
    // non-increasing in l1 for every R, so the optimum is too.
    EXPECT_LE(result.objective, previous + kObjectiveTolerance) << "l1 " << l1;
    previous = result.objective;
  }
}

TEST_P(IrlBackendTest, RewardCollapsesToZeroAboveTheThreshold) {
  const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  const DeterministicPolicy expert = CourseExpert(mdp);
  IrlOptions options;
  const IrlThreshold found = IrlL1Threshold(mdp, expert, options, *solver_);
  ASSERT_TRUE(found.found()) << found.message;
  const double threshold = found.l1;
  ASSERT_GT(threshold, 0.0);

  options.l1 = threshold * (1.0 + 1e-3);
  const IrlResult above = SolveIrl(mdp, expert, options, *solver_);
  ASSERT_TRUE(above.solved());
  EXPECT_EQ(above.nonzeros, 0);
  EXPECT_NEAR(above.objective, 0.0, kObjectiveTolerance);

  options.l1 = threshold * (1.0 - 1e-3);
  const IrlResult below = SolveIrl(mdp, expert, options, *solver_);
  ASSERT_TRUE(below.solved());
  EXPECT_GT(below.nonzeros, 0);
  // The threshold's maximiser scaled to rmax gains 1e-3 x threshold per unit
  // of ||R||_1 here, so the optimum is clearly positive.
  EXPECT_GT(below.objective, 1e-6);
}

// The LP is homogeneous in rmax: R and the objective at rmax c are c times
// those at rmax 1, and l1 does not scale (it weighs two terms that both scale
// with R). SolveIrl solves for rmax 1 and scales back, so the law is checked
// here against the LP built and solved at rmax c itself, for c where that LP
// is well within both backends' reach; then for rmax from 1e-300 to 1e300,
// where only the scaled solve works (CLP asserted), the answer must obey the
// law and make the expert optimal by the oracle.
TEST_P(IrlBackendTest, RmaxOfAnyMagnitudeScalesTheAnswer) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const DeterministicPolicy expert = CourseExpert(mdp);
  const DenseOracle oracle(mdp, expert, 0.9);
  for (const IrlFormulation formulation : kFormulations) {
    IrlOptions options;
    options.formulation = formulation;
    const IrlResult unit = SolveIrl(mdp, expert, options, *solver_);
    ASSERT_TRUE(unit.solved()) << unit.summary.message;
    ASSERT_GT(unit.objective, 0.1);
    for (const double c : {0.1, 10.0, 1000.0}) {
      IrlOptions scaled = options;
      scaled.rmax = c;
      const LpResult direct = solver_->Solve(
          BuildIrlLp(mdp, expert, scaled, formulation).problem, {});
      ASSERT_TRUE(direct.optimal()) << direct.message;
      EXPECT_LT(RelativeDifference(direct.objective / c, unit.objective),
                kObjectiveTolerance)
          << "rmax " << c;
    }
    for (const double c :
         {1e-300, 1e-200, 1e-25, 1e-8, 1e8, 1e25, 1e200, 1e300}) {
      SCOPED_TRACE(internal::StrFormat("%s, rmax %g",
                                       IrlFormulationName(formulation), c));
      IrlOptions scaled = options;
      scaled.rmax = c;
      const IrlResult result = SolveIrl(mdp, expert, scaled, *solver_);
      ASSERT_TRUE(result.solved()) << result.summary.message;
      EXPECT_LT(RelativeDifference(result.objective / c, unit.objective),
                kObjectiveTolerance);
      std::vector<double> shrunk = result.reward;
      for (double& r : shrunk) r /= c;
      EXPECT_LE(oracle.LargestGain(shrunk), kAdvantageTolerance);
      EXPECT_LT(RelativeDifference(oracle.Objective(shrunk, options.l1),
                                   unit.objective),
                kObjectiveTolerance);
      EXPECT_TRUE(result.expert_optimal);
      EXPECT_EQ(result.nonzeros, unit.nonzeros);
    }
  }
}

// Above IrlCollapseBound, which bounds the threshold, R = 0 is the only
// optimum for every l1: 1e25 (which CLP asserted on) and 1e300 give R = 0,
// objective 0, as 2x the bound does.
TEST_P(IrlBackendTest, HugeL1GivesZeroReward) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const DeterministicPolicy expert = CourseExpert(mdp);
  IrlOptions options;
  const double bound = IrlCollapseBound(mdp, options.gamma);
  EXPECT_DOUBLE_EQ(bound, 2.0 * 15 / (1.0 - 0.9));
  const IrlThreshold threshold = IrlL1Threshold(mdp, expert, options, *solver_);
  ASSERT_TRUE(threshold.found()) << threshold.message;
  EXPECT_LE(threshold.l1, bound);
  for (const IrlFormulation formulation : kFormulations) {
    for (const double l1 : {2.0 * bound, 1e25, 1e300}) {
      SCOPED_TRACE(internal::StrFormat("%s, l1 %g",
                                       IrlFormulationName(formulation), l1));
      options.formulation = formulation;
      options.l1 = l1;
      const IrlResult result = SolveIrl(mdp, expert, options, *solver_);
      ASSERT_TRUE(result.solved()) << result.summary.message;
      EXPECT_EQ(result.nonzeros, 0);
      EXPECT_NEAR(result.objective, 0.0, kObjectiveTolerance);
      EXPECT_TRUE(result.expert_optimal);
    }
  }
}

// Much public IRL code (MatthewJA/Inverse-Reinforcement-Learning's
// irl/linear_irl.py and its many copies) builds the rows as
// (P_pi(s)(s) - P_a(s)) (I - gamma P_{pi(s)})^-1: the inverse of the matrix of
// the single action pi(s), not of the policy's own P_pi. The rewards it finds
// do not make the expert optimal; ours do.
TEST_P(IrlBackendTest, SingleActionInverseWouldNotMakeTheExpertOptimal) {
  const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  const DeterministicPolicy expert = CourseExpert(mdp);
  // l1 = 0: CLP's simplex stops short of the optimum of this LP for l1 > 0
  // ("unscaled problem has dual infeasibilities", objectives below R = 0's);
  // with l1 = 0 both backends agree on it (objective 19.3256). GLPK shows the
  // same failure at the course's l1 = 0.5 (a gain of 0.54).
  IrlOptions options;
  options.l1 = 0.0;
  const int S = mdp.num_states();
  const DenseTransitions t = mdp.ToDense();
  std::vector<Eigen::MatrixXd> inverse_of_action;
  for (int a = 0; a < mdp.num_actions(); ++a) {
    Eigen::MatrixXd p(S, S);
    for (int s = 0; s < S; ++s) {
      for (int next = 0; next < S; ++next) p(s, next) = t(s, a, next);
    }
    inverse_of_action.push_back(
        (Eigen::MatrixXd::Identity(S, S) - options.gamma * p).inverse());
  }
  // The same LP as our dense one in every other respect: R, m, t and their
  // bounds; the rows of the bug.
  LpProblem lp(LpSense::kMaximize);
  for (int s = 0; s < S; ++s) lp.AddColumn(-options.rmax, options.rmax, 0.0);
  std::vector<int> m(S, -1);
  for (int s = 0; s < S; ++s) {
    if (!mdp.is_terminal(s)) {
      m[s] = lp.AddColumn(0.0, 2.0 * options.rmax / (1.0 - options.gamma), 1);
    }
  }
  const int abs = lp.num_cols();
  for (int s = 0; s < S; ++s) {
    lp.AddColumn(0.0, options.rmax, -options.l1);
    lp.AddRow(-LpProblem::kInfinity, 0.0, {{s, 1.0}, {abs + s, -1.0}});
    lp.AddRow(0.0, LpProblem::kInfinity, {{s, 1.0}, {abs + s, 1.0}});
  }
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) continue;
    for (int a = 0; a < mdp.num_actions(); ++a) {
      if (a == expert[s]) continue;
      Eigen::RowVectorXd difference(S);
      for (int next = 0; next < S; ++next) {
        difference[next] = t(s, expert[s], next) - t(s, a, next);
      }
      const Eigen::RowVectorXd row = difference * inverse_of_action[expert[s]];
      std::vector<LpTerm> terms = {{m[s], -1.0}};
      for (int next = 0; next < S; ++next) terms.push_back({next, row[next]});
      lp.AddRow(0.0, LpProblem::kInfinity, terms);
    }
  }
  const LpResult bug = solver_->Solve(lp, {});
  ASSERT_TRUE(bug.optimal()) << bug.message;
  ASSERT_EQ(bug.call_status, LpCallStatus::kOk) << bug.message;
  const std::vector<double> bug_reward(bug.primal.begin(),
                                       bug.primal.begin() + S);
  const DenseOracle oracle(mdp, expert, options.gamma);
  EXPECT_GT(oracle.LargestGain(bug_reward), 1e-3);

  const IrlResult ours = SolveIrl(mdp, expert, options, *solver_);
  ASSERT_TRUE(ours.solved());
  EXPECT_LE(oracle.LargestGain(ours.reward), kAdvantageTolerance);
}

TEST_P(IrlBackendTest, SolverLimitIsReportedNotThrown) {
  const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  LpOptions limited;
  limited.iteration_limit = 0;
  const IrlResult result =
      SolveIrl(mdp, CourseExpert(mdp), IrlOptions{}, *solver_, limited);
  EXPECT_FALSE(result.solved());
  EXPECT_NE(result.lp.status, LpStatus::kOptimal);
  EXPECT_THAT(result.summary.message, HasSubstr("LP " + GetParam()));
  EXPECT_THAT(result.summary.message,
              HasSubstr(LpStatusName(result.lp.status)));
  EXPECT_THAT(result.reward, IsEmpty());
  EXPECT_EQ(result.summary.termination, Termination::kFailed);
  EXPECT_EQ(result.summary.iterations, result.lp.iterations);
}

// The Summary says what the rest of the result says: converged exactly when
// solved, the LP's own iteration count, a time that contains the building.
TEST_P(IrlBackendTest, SummaryAgreesWithTheResult) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  IrlOptions options;
  options.formulation = IrlFormulation::kSparse;
  const IrlResult result = SolveIrl(mdp, CourseExpert(mdp), options, *solver_);
  ASSERT_TRUE(result.solved()) << result.summary.message;
  const Summary& summary = result.summary;
  EXPECT_EQ(summary.termination, Termination::kConverged);
  EXPECT_EQ(summary.algorithm, "irl-sparse");
  EXPECT_EQ(summary.iterations, result.lp.iterations);
  EXPECT_GE(summary.seconds, result.build_seconds);
  EXPECT_GE(result.build_seconds, 0.0);
  EXPECT_THAT(summary.BriefReport(),
              HasSubstr("irl-sparse: LP " + GetParam() + ": optimal"));
}

INSTANTIATE_TEST_SUITE_P(AllBackends, IrlBackendTest,
                         ::testing::ValuesIn(AvailableLpBackends()));

// ---------------------------------------------------------------------------
// Across backends, and without any.

TEST(IrlCrossBackendTest, BackendsReachTheSameOptimum) {
  const std::vector<std::string> backends = AvailableLpBackends();
  if (backends.size() < 2) GTEST_SKIP() << "one backend compiled in";
  for (const NamedWorld& world : Worlds()) {
    const Mdp mdp = world.build();
    const DeterministicPolicy expert = CourseExpert(mdp);
    for (const IrlFormulation formulation : kFormulations) {
      IrlOptions options;
      options.formulation = formulation;
      std::vector<double> objectives;
      for (const std::string& backend : backends) {
        const IrlResult result =
            SolveIrl(mdp, expert, options, *CreateLpSolver(backend));
        ASSERT_TRUE(result.solved()) << result.summary.message;
        objectives.push_back(result.objective);
      }
      for (size_t k = 1; k < objectives.size(); ++k) {
        EXPECT_LT(RelativeDifference(objectives[k], objectives[0]),
                  kObjectiveTolerance)
            << world.name << " " << IrlFormulationName(formulation) << ": "
            << backends[k] << " vs " << backends[0];
      }
    }
  }
}

TEST(IrlInputTest, BadInputIsRejectedWithTheReason) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const DeterministicPolicy expert = CourseExpert(mdp);
  const std::vector<std::string> backends = AvailableLpBackends();
  if (backends.empty()) GTEST_SKIP() << "no LP backend compiled in";
  const std::unique_ptr<LpSolver> solver = CreateLpSolver(backends[0]);
  const auto message = [&](const IrlOptions& options,
                           const DeterministicPolicy& policy) -> std::string {
    try {
      SolveIrl(mdp, policy, options, *solver);
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "no exception";
  };
  IrlOptions options;
  options.l1 = -0.1;
  EXPECT_THAT(message(options, expert), HasSubstr("l1 weight must be"));
  options = {};
  options.rmax = 0.0;
  EXPECT_THAT(message(options, expert), HasSubstr("rmax must be"));
  options.rmax = std::numeric_limits<double>::infinity();
  EXPECT_THAT(message(options, expert), HasSubstr("rmax must be"));
  options = {};
  options.gamma = 1.0;
  EXPECT_THAT(message(options, expert), HasSubstr("gamma in [0, 1)"));
  EXPECT_THAT(message({}, DeterministicPolicy(5, 0)),
              HasSubstr("policy has 5 actions for 16 states"));
  DeterministicPolicy out_of_range = expert;
  out_of_range[3] = 4;
  EXPECT_THAT(message({}, out_of_range), HasSubstr("state 3 has action 4"));
  EXPECT_THROW(ParseIrlFormulation("both"), InvalidInput);
}

// ---------------------------------------------------------------------------
// The two re-planning models.

// With the lake's own reward as R (per cell kind, paid on arrival), the
// course's re-run model is the lake itself.
TEST(IrlModelTest, RewardOnArrivalWithTheLakeRewardIsTheLake) {
  const LakeMap map = FrozenLake8x8Map();
  const Mdp mdp = BuildFrozenLake(map);
  std::vector<double> reward(mdp.num_states(), 0.0);
  for (int s = 0; s < mdp.num_states(); ++s) {
    reward[s] = map.cells[s] == 'H' ? -1.0 : map.cells[s] == 'G' ? 1.0 : 0.0;
  }
  const Mdp rerun = RewardOnArrivalModel(mdp, reward);
  ASSERT_EQ(rerun.num_entries(), mdp.num_entries());
  for (int64_t k = 0; k < mdp.num_entries(); ++k) {
    EXPECT_EQ(rerun.rewards()[k], mdp.rewards()[k]);
    EXPECT_EQ(rerun.probabilities()[k], mdp.probabilities()[k]);
  }
  for (int s = 0; s < mdp.num_states(); ++s) {
    EXPECT_EQ(rerun.is_terminal(s), mdp.is_terminal(s));
  }
}

// LpRewardModel against the literal absorbing model (terminal states turned
// into non-terminal self-loops paying R(s), every state paying R(s) on
// leaving it): the same optimal values on every non-terminal state.
TEST(IrlModelTest, LpRewardModelIsTheAbsorbingModel) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const int S = mdp.num_states();
  std::vector<double> reward(S);
  for (int s = 0; s < S; ++s) reward[s] = std::sin(1.0 + s);
  const double gamma = 0.9;
  const DenseTransitions t = mdp.ToDense();
  MdpBuilder absorbing(S, mdp.num_actions());
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      for (int next = 0; next < S; ++next) {
        if (t(s, a, next) > 0) {
          absorbing.AddTransition(s, a, next, t(s, a, next), reward[s]);
        }
      }
    }
  }
  PlanningOptions exact;
  exact.gamma = gamma;
  exact.tolerance = 1e-13;
  exact.max_iterations = 100000;
  const PlanningResult expected = Plan(std::move(absorbing).Build(), exact);
  const PlanningResult actual = Plan(LpRewardModel(mdp, reward, gamma), exact);
  for (int s = 0; s < S; ++s) {
    if (!mdp.is_terminal(s)) {
      EXPECT_NEAR(actual.values[s], expected.values[s], 1e-10) << "state " << s;
    }
  }
}

// Near gamma = 1 re-planning must still reach V*: its values against a dense
// solve of the re-planned policy's equations, written here, and that policy
// against every one-step deviation (a fixed point of T_pi that no action
// improves is V*).
TEST(IrlModelTest, ReplanningReachesVStarNearGammaOne) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  std::vector<double> reward(S);
  for (int s = 0; s < S; ++s) reward[s] = std::sin(1.0 + s);
  const double gamma = 1.0 - 1e-6;
  const Mdp model = RewardOnArrivalModel(mdp, reward);
  const Replanning replanning =
      Replan(model, CourseExpert(mdp), gamma, kDefaultTieTolerance);
  ASSERT_TRUE(replanning.plan.summary.converged())
      << replanning.plan.summary.message;
  const DeterministicPolicy& policy = replanning.plan.policy;
  const DenseTransitions t = model.ToDense();
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(S, S);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(S);
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) continue;
    r[s] = model.expected_reward(s, policy[s]);
    for (int next = 0; next < S; ++next) {
      m(s, next) -= gamma * t(s, policy[s], next);
    }
  }
  const Eigen::VectorXd v = m.fullPivLu().solve(r);
  // The condition number of I - gamma P_pi is at most about 2 / (1 - gamma):
  // 2e6 ulps of the values' scale.
  const double tolerance = 1e-8 * std::max(1.0, v.cwiseAbs().maxCoeff());
  for (int s = 0; s < S; ++s) {
    EXPECT_NEAR(replanning.plan.values[s], v[s], tolerance) << "state " << s;
    if (mdp.is_terminal(s)) continue;
    for (int a = 0; a < A; ++a) {
      double q = model.expected_reward(s, a);
      for (int next = 0; next < S; ++next) q += gamma * t(s, a, next) * v[next];
      EXPECT_LE(q, v[s] + tolerance) << "state " << s << " action " << a;
    }
  }
}

// Why the two re-runs differ only through the terminal states: with
// R(G) = 0, V*_lp(s) = R(s) + gamma V*_arrival(s) (the LP's model pays R(s)
// one step earlier, undiscounted), so both have the same greedy actions; a
// reward on G is paid once on arrival in the course's re-run but forever,
// worth R(G) / (1 - gamma), in the LP's model.
TEST(IrlModelTest, ModelsDifferOnlyThroughTheTerminalReward) {
  const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  const int S = mdp.num_states();
  std::vector<double> reward(S);
  for (int s = 0; s < S; ++s) reward[s] = std::cos(3.0 * s);
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) reward[s] = 0.0;
  }
  const double gamma = 0.9;
  PlanningOptions exact;
  exact.tolerance = 1e-13;
  exact.max_iterations = 100000;
  const PlanningResult arrival = Plan(RewardOnArrivalModel(mdp, reward), exact);
  const PlanningResult lp = Plan(LpRewardModel(mdp, reward, gamma), exact);
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) continue;
    EXPECT_NEAR(lp.values[s], reward[s] + gamma * arrival.values[s], 1e-10);
  }
  EXPECT_EQ(lp.policy, arrival.policy);
}

}  // namespace
}  // namespace bellman
