#include "bellman/algorithms/learning/td.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <vector>

#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/mdp/base/error.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/test_models.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using testing::MaxAbsDifference;

// A stochastic policy with every action possible: rows of U(0.1, 1.1)
// weights, normalised.
StochasticPolicy RandomPolicy(const Mdp& mdp, uint64_t seed) {
  Rng rng(seed);
  StochasticPolicy policy(mdp.num_states(), mdp.num_actions());
  for (int s = 0; s < mdp.num_states(); ++s) {
    const std::span<double> row = policy.mutable_row(s);
    double total = 0.0;
    for (double& p : row) total += (p = 0.1 + UniformDouble(rng));
    for (double& p : row) p /= total;
  }
  return policy;
}

// (T_pi v)(s) from the dense model T[s][a][s'] and r(s,a), independently of
// the CSR kernels the library uses; 0 at terminal states.
std::vector<double> DenseBackup(const Mdp& mdp, const StochasticPolicy& pi,
                                const std::vector<double>& v, double gamma) {
  const DenseTransitions t = mdp.ToDense();
  std::vector<double> out(mdp.num_states(), 0.0);
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_terminal(s)) continue;
    for (int a = 0; a < mdp.num_actions(); ++a) {
      double next = 0.0;
      for (int s2 = 0; s2 < mdp.num_states(); ++s2) next += t(s, a, s2) * v[s2];
      out[s] +=
          pi.probability(s, a) * (mdp.expected_reward(s, a) + gamma * next);
    }
  }
  return out;
}

AnyValueFunction Features(const char* spec, const Mdp& mdp) {
  return BuildValueFunction(ParseFeatureSpec(spec), mdp);
}

const LinearValueFunction& Linear(const AnyValueFunction& f) {
  return std::get<LinearValueFunction>(f);
}

Mdp Lake8x8() { return BuildFrozenLake(FrozenLake8x8Map()); }
Mdp Lake4x4() { return BuildFrozenLake(FrozenLake4x4Map()); }

// Calls run(nu, spec), traced, for each of `nus` and each kind of features
// online TD learns with: tabular, linear, a network.
void ForEachSetting(
    std::initializer_list<StateDistribution> nus,
    const std::function<void(StateDistribution, const char*)>& run) {
  for (const StateDistribution nu : nus) {
    for (const char* spec : {"tabular", "poly:2", "nn:4"}) {
      SCOPED_TRACE(std::string(StateDistributionName(nu)) + " " + spec);
      run(nu, spec);
    }
  }
}

constexpr double kGamma = 0.9;

// ---------------------------------------------------------------------------
// The course's theory (section 2.2), checked numerically.

// Eq. 12 at the exact V^pi for a stochastic pi: V = T_pi V, with T_pi computed
// from the dense model. The sparse LU leaves a residual of a few ulps of
// |V| / (1 - gamma); 1e-10 is far above that and far below any modelling
// error.
TEST(TdTheory, BellmanEquationHoldsAtVpi) {
  std::vector<Mdp> models = {testing::RandomMdp(30, 3, 4, 2, 1),
                             testing::RandomMdp(50, 2, 6, 0, 2), Lake8x8()};
  for (size_t m = 0; m < models.size(); ++m) {
    SCOPED_TRACE(m);
    const Mdp& mdp = models[m];
    const StochasticPolicy pi = RandomPolicy(mdp, 10 + m);
    const std::vector<double> v = EvaluatePolicyExact(mdp, pi, kGamma).values;
    EXPECT_LT(MaxAbsDifference(v, DenseBackup(mdp, pi, v, kGamma)), 1e-10);
  }
}

// Eq. 14: |f - V^pi| <= c / (1 - gamma) with c = max_s |f - T_pi f|, for 200
// random f per model (uniform in [-5, 5], 0 at terminal states), with c and
// the error computed here from the dense model.
TEST(TdTheory, BellmanErrorBoundsPredictionError) {
  std::vector<Mdp> models = {testing::RandomMdp(20, 3, 4, 2, 3),
                             testing::RandomMdp(15, 2, 3, 0, 4), Lake4x4(),
                             Lake8x8()};
  for (size_t m = 0; m < models.size(); ++m) {
    SCOPED_TRACE(m);
    const Mdp& mdp = models[m];
    const StochasticPolicy pi = RandomPolicy(mdp, 20 + m);
    const std::vector<double> v = EvaluatePolicyExact(mdp, pi, kGamma).values;
    const std::vector<double> nu = UniformOverNonTerminal(mdp);
    Rng rng(30 + m);
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<double> f(mdp.num_states(), 0.0);
      for (int s = 0; s < mdp.num_states(); ++s) {
        if (!mdp.is_terminal(s)) f[s] = 10.0 * UniformDouble(rng) - 5.0;
      }
      const double c = MaxAbsDifference(f, DenseBackup(mdp, pi, f, kGamma));
      // Rounding: the LU's V^pi is exact to ~1e-14; 1e-9 covers it.
      EXPECT_LE(MaxAbsDifference(f, v), c / (1.0 - kGamma) + 1e-9);
      const PredictionAssessment assessment =
          AssessPrediction(mdp, pi, f, nu, kGamma);
      EXPECT_TRUE(assessment.bound_holds);
      EXPECT_NEAR(assessment.bellman_error, c, 1e-12);
    }
  }
}

// f = V^pi + k on a model without terminal states: T_pi f = V^pi + gamma k, so
// c = (1 - gamma) k and the prediction error k equals c / (1 - gamma): the
// bound cannot be improved. (With a terminal state the shift is 0 there and
// the bound is no longer attained.)
TEST(TdTheory, BellmanErrorBoundIsTightForShiftedValues) {
  for (const uint64_t seed : {5, 6, 7}) {
    const Mdp mdp = testing::RandomMdp(25, 3, 5, 0, seed);
    const StochasticPolicy pi = RandomPolicy(mdp, seed);
    std::vector<double> f = EvaluatePolicyExact(mdp, pi, kGamma).values;
    const double k = 0.75;
    for (double& value : f) value += k;
    const PredictionAssessment assessment =
        AssessPrediction(mdp, pi, f, UniformOverNonTerminal(mdp), kGamma);
    EXPECT_NEAR(assessment.bellman_error, (1.0 - kGamma) * k, 1e-12);
    EXPECT_NEAR(assessment.sup_error, k, 1e-12);
    EXPECT_NEAR(assessment.bound, assessment.sup_error, 1e-11);
    EXPECT_TRUE(assessment.bound_holds);
  }
}

// The mean of the one-sample TD gradient g = (f(s) - r - gamma (1 - done)
// f(s')) grad f(s), s ~ nu, a ~ pi, s' ~ P, is (1/2) grad l_n (eq. 18). First
// exactly, by enumerating every (s, a, s') with its probability; then by
// Monte Carlo through online TD itself: one update of a batch of N samples
// with mu = 1 moves theta by exactly -mean(g). The Monte-Carlo check allows 5
// standard errors per component (the exact variance from the enumeration);
// with at most 65 components the false-failure probability is below
// 65 * 5.7e-7 < 4e-5.
TEST(TdTheory, OneSampleGradientIsUnbiased) {
  struct Case {
    Mdp mdp;
    const char* features;
  };
  std::vector<Case> cases;
  cases.push_back({Lake8x8(), "poly:2"});
  cases.push_back({Lake4x4(), "nn:6"});
  cases.push_back({testing::RandomMdp(12, 3, 4, 1, 8), "tabular"});
  for (size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE(cases[c].features);
    const Mdp& mdp = cases[c].mdp;
    const StochasticPolicy pi = RandomPolicy(mdp, 40 + c);
    const AnyValueFunction f = Features(cases[c].features, mdp);
    const std::vector<double> nu = UniformOverNonTerminal(mdp);
    // theta_n = theta_0 of online TD with seed 3: 0 for linear f (the
    // gradient is then -E[r grad f], not 0), the seeded weights of the net.
    constexpr uint64_t kSeed = 3;
    const std::vector<double> theta = InitialParameters(f, kSeed);
    const std::vector<double> values = ValuesOf(f, mdp, theta);

    const int P = static_cast<int>(theta.size());
    std::vector<double> mean(P, 0.0), second_moment(P, 0.0), grad_f(P);
    std::visit(
        [&](const auto& function) {
          for (int s = 0; s < mdp.num_states(); ++s) {
            if (mdp.is_terminal(s)) continue;
            std::fill(grad_f.begin(), grad_f.end(), 0.0);
            function.AccumulateGradient(s, theta, 1.0, grad_f);
            for (int a = 0; a < mdp.num_actions(); ++a) {
              const int64_t row = mdp.row(s, a);
              for (int32_t k = mdp.row_offsets()[row];
                   k < mdp.row_offsets()[row + 1]; ++k) {
                const int next = mdp.next_states()[k];
                const double p =
                    nu[s] * pi.probability(s, a) * mdp.probabilities()[k];
                // values[next] is 0 when next is terminal: (1 - done) f(s').
                const double delta =
                    values[s] - mdp.rewards()[k] - kGamma * values[next];
                for (int j = 0; j < P; ++j) {
                  mean[j] += p * delta * grad_f[j];
                  second_moment[j] += p * delta * delta * grad_f[j] * grad_f[j];
                }
              }
            }
          }
        },
        f);
    const std::vector<double> exact =
        ExactTdGradient(mdp, pi, f, theta, nu, kGamma);
    for (int j = 0; j < P; ++j) EXPECT_NEAR(mean[j], 0.5 * exact[j], 1e-12);

    constexpr int64_t kSamples = 200000;
    OnlineTdOptions options;
    options.gamma = kGamma;
    options.samples = kSamples;
    options.batch_size = kSamples;
    options.step_size = 1.0;
    options.schedule = StepSchedule::kConstant;
    options.seed = kSeed;
    const TdResult one_step = RunOnlineTd(mdp, pi, f, options);
    for (int j = 0; j < P; ++j) {
      const double monte_carlo = theta[j] - one_step.parameters[j];
      const double variance = second_moment[j] - mean[j] * mean[j];
      const double standard_error = std::sqrt(variance / kSamples);
      // 1e-12: the rounding of theta_0 - theta_1.
      EXPECT_LE(std::abs(monte_carlo - mean[j]), 5.0 * standard_error + 1e-12)
          << "parameter " << j;
    }
  }
}

// With one-hot features f can equal V^pi, and TD with Robbins-Monro steps
// converges to it. On 12 states with uniform nu each state is updated N/11
// times; the error of such a running average of targets (|r| <= 1, |V| <= 10)
// is of order 10 / sqrt(N / 11) / (1 - gamma) in the worst state, about 0.07
// at N = 2e6 on a sup norm over 11 states: the run must get below 0.1, and
// improve on a run 16 times shorter.
TEST(TdTheory, TabularTdConvergesToVpi) {
  const Mdp mdp = testing::RandomMdp(12, 3, 4, 1, 9);
  const StochasticPolicy pi = RandomPolicy(mdp, 9);
  const std::vector<double> v = EvaluatePolicyExact(mdp, pi, kGamma).values;
  const AnyValueFunction f = Features("tabular", mdp);
  OnlineTdOptions options;
  options.gamma = kGamma;
  options.step_size = 0.5;
  options.decay_updates = 1000;
  options.samples = 125000;
  const double short_error =
      MaxAbsDifference(RunOnlineTd(mdp, pi, f, options).values, v);
  options.samples = 2000000;
  const TdResult result = RunOnlineTd(mdp, pi, f, options);
  const double long_error = MaxAbsDifference(result.values, v);
  EXPECT_LT(long_error, 0.1);
  EXPECT_LT(long_error, short_error);
  EXPECT_TRUE(
      AssessPrediction(mdp, pi, result.values, result.state_weights, kGamma)
          .bound_holds);
}

// Fitted TD with the squared loss stops at a zero of the projected Bellman
// residual R, which for linear f is LSTD's A theta = b: on the same buffer
// both give the same values to 1e-6. The value error R leaves is about R /
// (nu_min (1 - gamma)): tabular features need R < 1e-9 (nu_min ~ 1/60);
// the dense families, whose A is better conditioned, 1e-8.
TEST(TdTheory, FittedTdWithSquaredLossMeetsLstd) {
  const Mdp mdp = Lake8x8();
  const StochasticPolicy pi(mdp.num_states(), mdp.num_actions());
  Rng rng(12);
  const ReplayBuffer buffer =
      CollectSamples(mdp, pi, StateDistribution::kUniform, 20000, 100, rng);
  const TransitionTable table = TabulateTransitions(buffer.transitions());
  for (const char* spec : {"tabular", "poly:3", "rbf:3"}) {
    SCOPED_TRACE(spec);
    const AnyValueFunction f = Features(spec, mdp);
    FittedTdOptions fitted;
    fitted.gamma = kGamma;
    fitted.tolerance = std::string(spec) == "tabular" ? 1e-9 : 1e-8;
    const TdResult by_ceres = RunFittedTd(mdp, table, f, fitted);
    ASSERT_TRUE(by_ceres.summary.converged()) << by_ceres.summary.message;
    LstdOptions lstd;
    lstd.gamma = kGamma;
    const TdResult closed_form = RunLstd(mdp, table, Linear(f), lstd);
    ASSERT_TRUE(closed_form.summary.converged()) << closed_form.summary.message;
    EXPECT_LT(MaxAbsDifference(by_ceres.values, closed_form.values), 1e-6);
  }
}

// ---------------------------------------------------------------------------
// LSTD.

// The model-based LSTD with one-hot features and nu > 0 on every non-terminal
// state is the linear system of V^pi itself.
TEST(Lstd, ModelBasedTabularIsExactVpi) {
  for (const testing::NamedModel& model : testing::WorldModels()) {
    SCOPED_TRACE(model.name);
    const Mdp mdp = model.build();
    const StochasticPolicy pi = RandomPolicy(mdp, 13);
    const TransitionTable table =
        ExpectedTransitions(mdp, pi, UniformOverNonTerminal(mdp));
    LstdOptions options;
    options.gamma = kGamma;
    const TdResult result =
        RunLstd(mdp, table, Linear(Features("tabular", mdp)), options);
    ASSERT_TRUE(result.summary.converged());
    EXPECT_LT(MaxAbsDifference(result.values,
                               EvaluatePolicyExact(mdp, pi, kGamma).values),
              1e-10);
  }
}

// With features that cannot represent V^pi, LSTD's answer satisfies the
// projected Bellman equation Phi' D (f - T_pi f) = 0, D = diag(nu), checked
// with T_pi from the dense model.
TEST(Lstd, ModelBasedSolvesTheProjectedBellmanEquation) {
  const Mdp mdp = Lake8x8();
  const StochasticPolicy pi = RandomPolicy(mdp, 14);
  const std::vector<double> nu = UniformOverNonTerminal(mdp);
  for (const char* spec : {"poly:2", "rbf:3"}) {
    SCOPED_TRACE(spec);
    const AnyValueFunction f = Features(spec, mdp);
    LstdOptions options;
    options.gamma = kGamma;
    const TdResult result =
        RunLstd(mdp, ExpectedTransitions(mdp, pi, nu), Linear(f), options);
    ASSERT_TRUE(result.summary.converged());
    const std::vector<double> backed_up =
        DenseBackup(mdp, pi, result.values, kGamma);
    std::vector<double> projected(Linear(f).num_parameters(), 0.0);
    for (int s = 0; s < mdp.num_states(); ++s) {
      Linear(f).AccumulateGradient(s, result.parameters,
                                   nu[s] * (result.values[s] - backed_up[s]),
                                   projected);
    }
    for (const double component : projected) EXPECT_NEAR(component, 0.0, 1e-12);
    // And it is not V^pi: the check above is not vacuous.
    EXPECT_GT(MaxAbsDifference(result.values,
                               EvaluatePolicyExact(mdp, pi, kGamma).values),
              1e-3);
  }
}

// Tabular LSTD on a buffer is the value of the buffer's empirical model:
// theta(s) = mean over the transitions from s of r + gamma (1 - done)
// theta(s'), checked here by hand; states the buffer never starts from keep
// theta = 0.
TEST(Lstd, TabularOnABufferIsTheEmpiricalModelsValue) {
  const Mdp mdp = Lake8x8();
  const StochasticPolicy pi(mdp.num_states(), mdp.num_actions());
  Rng rng(15);
  const ReplayBuffer buffer =
      CollectSamples(mdp, pi, StateDistribution::kOnPolicy, 3000, 30, rng);
  LstdOptions options;
  options.gamma = kGamma;
  const TdResult result =
      RunLstd(mdp, TabulateTransitions(buffer.transitions()),
              Linear(Features("tabular", mdp)), options);
  ASSERT_TRUE(result.summary.converged()) << result.summary.message;
  std::vector<double> sum(64, 0.0), count(64, 0.0);
  for (const Transition& t : buffer.transitions()) {
    sum[t.state] +=
        t.reward + (t.done ? 0.0 : kGamma * result.values[t.next_state]);
    count[t.state] += 1.0;
  }
  int unseen = 0;
  for (int s = 0; s < 64; ++s) {
    if (count[s] == 0.0) {
      EXPECT_EQ(result.parameters[s], 0.0);
      ++unseen;
    } else {
      EXPECT_NEAR(result.values[s], sum[s] / count[s], 1e-10) << s;
    }
  }
  EXPECT_GT(unseen, 0);  // G at least: the check of unseen states ran
}

TEST(Lstd, SingularSystemIsAFailureNotAnAnswer) {
  const Mdp mdp = Lake8x8();
  TransitionTable table;
  table.entries.push_back({0, 1, 0.0, false, 1.0});
  table.total_weight = 1.0;
  LstdOptions options;
  const TdResult result =
      RunLstd(mdp, table, Linear(Features("poly:3", mdp)), options);
  EXPECT_EQ(result.summary.termination, Termination::kFailed);
  EXPECT_THAT(result.summary.message, HasSubstr("singular"));
  EXPECT_TRUE(result.values.empty());
}

TEST(TabulateTransitions, MergesDuplicatesKeepingTheSums) {
  const std::vector<Transition> transitions = {
      {0, 1, 0.5, 2, false}, {1, 0, 1.0, 3, true}, {0, 2, 0.5, 2, false}};
  const TransitionTable table = TabulateTransitions(transitions);
  ASSERT_EQ(table.entries.size(), 2u);
  EXPECT_EQ(table.total_weight, 3.0);
  EXPECT_EQ(table.entries[0].state, 0);
  EXPECT_EQ(table.entries[0].weight, 2.0);
  EXPECT_EQ(table.entries[1].state, 1);
  EXPECT_TRUE(table.entries[1].done);
}

// ---------------------------------------------------------------------------
// Online TD.

// On a fixed buffer, TD with s drawn uniformly from it has LSTD on the buffer
// as its fixed point. Each of the ~60 sampled states gets ~N/60 = 3e4 updates
// with steps ~ 1/n: the remaining error is of order 1 / sqrt(3e4) / (1 -
// gamma) ~ 0.06 at worst, and the tolerance is 0.1.
TEST(OnlineTd, ReplayMeetsLstdOnTheSameBuffer) {
  const Mdp mdp = Lake8x8();
  const StochasticPolicy pi = RandomPolicy(mdp, 16);
  Rng rng(16);
  const ReplayBuffer buffer =
      CollectSamples(mdp, pi, StateDistribution::kUniform, 20000, 100, rng);
  const AnyValueFunction f = Features("tabular", mdp);
  LstdOptions lstd;
  const TdResult oracle =
      RunLstd(mdp, TabulateTransitions(buffer.transitions()), Linear(f), lstd);
  OnlineTdOptions options;
  options.samples = 2000000;
  options.batch_size = 4;
  options.step_size = 1.0;
  options.decay_updates = 2000;
  const TdResult online = RunOnlineTdOnBuffer(mdp, buffer, f, options);
  EXPECT_LT(MaxAbsDifference(online.values, oracle.values), 0.1);
  EXPECT_EQ(online.samples, 2000000);
  EXPECT_EQ(online.summary.iterations, 500000);
}

// Online TD on the on-policy stream and from a replay buffer both estimate
// V^pi: every run is bounded by its own Bellman error (eq. 14), and tabular
// runs land near V^pi on the states the policy visits often.
TEST(OnlineTd, OnPolicyAndReplayRunsRespectTheBound) {
  const Mdp mdp = Lake4x4();
  const StochasticPolicy pi(mdp.num_states(), mdp.num_actions());
  ForEachSetting({StateDistribution::kOnPolicy, StateDistribution::kReplay},
                 [&](StateDistribution nu, const char* spec) {
                   OnlineTdOptions options;
                   options.state_distribution = nu;
                   options.samples = 200000;
                   options.horizon = 50;
                   options.step_size = std::string(spec) == "nn:4" ? 0.05 : 0.5;
                   const AnyValueFunction f = Features(spec, mdp);
                   const TdResult result = RunOnlineTd(mdp, pi, f, options);
                   const PredictionAssessment assessment =
                       AssessPrediction(mdp, pi, result.values,
                                        result.state_weights, options.gamma);
                   EXPECT_TRUE(assessment.bound_holds);
                   double total = 0.0;
                   for (const double w : result.state_weights) total += w;
                   EXPECT_NEAR(total, 1.0, 1e-12);
                   if (std::string(spec) == "tabular") {
                     // The last steps are mu ~ 0.5 / 21 ~ 0.024; TD with step
                     // mu keeps a per-state spread of about sqrt(mu / 2) sigma
                     // ~ 0.08 for targets of spread sigma ~ 0.5, before
                     // bootstrapping mixes neighbours: the visit-weighted mean
                     // error must be below 0.2.
                     EXPECT_LT(assessment.nu_weighted_error, 0.2);
                   }
                 });
}

TEST(OnlineTd, SameSeedSameAnswer) {
  const Mdp mdp = Lake4x4();
  const StochasticPolicy pi(mdp.num_states(), mdp.num_actions());
  OnlineTdOptions options;
  options.samples = 10000;
  const AnyValueFunction f = Features("rbf:2", mdp);
  EXPECT_EQ(RunOnlineTd(mdp, pi, f, options).parameters,
            RunOnlineTd(mdp, pi, f, options).parameters);
  OnlineTdOptions other = options;
  other.seed = 2;
  EXPECT_NE(RunOnlineTd(mdp, pi, f, options).parameters,
            RunOnlineTd(mdp, pi, f, other).parameters);
}

TEST(OnlineTdOptions, RejectsOutOfRangeSettingsNamingThem) {
  const struct {
    void (*change)(OnlineTdOptions&);
    const char* message;
  } cases[] = {
      {[](OnlineTdOptions& o) { o.samples = 0; }, "number of samples"},
      {[](OnlineTdOptions& o) { o.step_size = 0.0; }, "step size"},
      {[](OnlineTdOptions& o) { o.step_size = -1.0; }, "step size"},
      {[](OnlineTdOptions& o) { o.batch_size = 0; }, "batch size"},
      {[](OnlineTdOptions& o) { o.horizon = 0; }, "horizon"},
      {[](OnlineTdOptions& o) { o.gamma = 1.0; }, "gamma"},
      {[](OnlineTdOptions& o) { o.decay_updates = 0.0; }, "decay"},
  };
  for (const auto& c : cases) {
    OnlineTdOptions options;
    c.change(options);
    std::string error;
    EXPECT_FALSE(options.IsValid(&error));
    EXPECT_THAT(error, HasSubstr(c.message));
  }
  std::string error;
  EXPECT_TRUE(OnlineTdOptions().IsValid(&error));
}

TEST(OnlineTd, RejectsAValueFunctionOfAnotherModel) {
  const Mdp small = Lake4x4();
  const Mdp large = Lake8x8();
  EXPECT_THROW(RunOnlineTd(small, StochasticPolicy(16, 4),
                           Features("tabular", large), OnlineTdOptions()),
               InvalidInput);
}

// ---------------------------------------------------------------------------
// Fitted TD.

// Ceres evaluates residual blocks on several threads, each writing its own
// rows; the answer must not depend on the thread count. The cost is summed in
// another order, which can move Ceres's last accepted step, so both answers
// are the same fixed point to within what the tolerance 1e-8 on R leaves:
// R / (nu_min (1 - gamma)) with nu_min ~ 1/340, about 3e-5; 1e-5 is asked.
TEST(FittedTd, SameAnswerForOneAndTwoThreads) {
  const Mdp mdp = BuildFrozenLake(RandomLakeMap(20, 20, 0.15, 3));
  const StochasticPolicy pi(mdp.num_states(), mdp.num_actions());
  Rng rng(17);
  const TransitionTable table = TabulateTransitions(
      CollectSamples(mdp, pi, StateDistribution::kUniform, 40000, 100, rng)
          .transitions());
  // tabular (400 parameters) takes the sparse solver, poly:3 the dense one.
  for (const char* spec : {"tabular", "poly:3"}) {
    SCOPED_TRACE(spec);
    const AnyValueFunction f = Features(spec, mdp);
    FittedTdOptions options;
    options.num_threads = 1;
    const TdResult one = RunFittedTd(mdp, table, f, options);
    options.num_threads = 2;
    const TdResult two = RunFittedTd(mdp, table, f, options);
    ASSERT_TRUE(one.summary.converged()) << one.summary.message;
    ASSERT_TRUE(two.summary.converged()) << two.summary.message;
    EXPECT_LT(MaxAbsDifference(one.values, two.values), 1e-5);
  }
}

// Huber and soft-L1 regressions converge to their own fixed points: there
// the projected residual sum_i w_i psi(e_i) phi(s_i) vanishes, with the
// influence function psi written out here (Huber: e inside +-delta, delta
// sign(e) beyond; soft-L1: e / sqrt(1 + (e / delta)^2)). A very large delta
// makes Huber the squared loss, whose fixed point is LSTD.
TEST(FittedTd, HuberAndSoftL1ReachTheirFixedPoints) {
  const Mdp mdp = Lake8x8();
  const StochasticPolicy pi = RandomPolicy(mdp, 18);
  Rng rng(18);
  const TransitionTable table = TabulateTransitions(
      CollectSamples(mdp, pi, StateDistribution::kUniform, 20000, 100, rng)
          .transitions());
  const AnyValueFunction f = Features("poly:3", mdp);
  const LinearValueFunction& linear = Linear(f);
  for (const RegressionLoss loss :
       {RegressionLoss::kHuber, RegressionLoss::kSoftL1}) {
    SCOPED_TRACE(RegressionLossName(loss));
    FittedTdOptions options;
    options.loss = loss;
    options.loss_scale = 0.05;
    const TdResult result = RunFittedTd(mdp, table, f, options);
    ASSERT_TRUE(result.summary.converged()) << result.summary.message;
    std::vector<double> projected(linear.num_parameters(), 0.0);
    int clipped = 0;
    for (const WeightedTransition& t : table.entries) {
      const double e =
          result.values[t.state] - t.reward -
          (t.done ? 0.0 : options.gamma * result.values[t.next_state]);
      const double delta = options.loss_scale;
      const double psi = loss == RegressionLoss::kHuber
                             ? std::clamp(e, -delta, delta)
                             : e / std::sqrt(1.0 + (e / delta) * (e / delta));
      clipped += std::abs(e) > delta;
      linear.AccumulateGradient(t.state, result.parameters,
                                t.weight / table.total_weight * psi, projected);
    }
    // The run stopped once this residual, computed by Ceres's loss, was below
    // the tolerance.
    for (const double component : projected) {
      EXPECT_LT(std::abs(component), options.tolerance);
    }
    EXPECT_GT(clipped, 0);  // the loss is not the squared one on this data
  }
  FittedTdOptions huge;
  huge.loss = RegressionLoss::kHuber;
  huge.loss_scale = 1e6;
  EXPECT_LT(MaxAbsDifference(RunFittedTd(mdp, table, f, huge).values,
                             RunLstd(mdp, table, linear, LstdOptions()).values),
            1e-6);
}

// A network trained by fitted TD still obeys the bound, and with 8 tanh units
// over two coordinates it gets within the lake's scale of V^pi.
TEST(FittedTd, NetworkConvergesAndRespectsTheBound) {
  const Mdp mdp = Lake4x4();
  const StochasticPolicy pi(mdp.num_states(), mdp.num_actions());
  const std::vector<double> nu = UniformOverNonTerminal(mdp);
  const TransitionTable table = ExpectedTransitions(mdp, pi, nu);
  FittedTdOptions options;
  options.tolerance = 1e-8;
  const TdResult result =
      RunFittedTd(mdp, table, Features("nn:8", mdp), options);
  ASSERT_NE(result.summary.termination, Termination::kFailed)
      << result.summary.message;
  const PredictionAssessment assessment =
      AssessPrediction(mdp, pi, result.values, nu, options.gamma);
  EXPECT_TRUE(assessment.bound_holds);
  EXPECT_LT(assessment.sup_error, 0.5);
}

// Features 1e-3 at the start and 1e306 elsewhere, with a buffer that only
// starts from S (horizon 1): the first regression puts theta near 1e3, and
// the next targets overflow. The outer step sees its residual is not finite
// and stops before Ceres is handed those targets: no answer, and a message
// that says why.
TEST(FittedTd, TargetsBeyondADoubleAreDivergenceNotAnAnswer) {
  FrozenLakeDynamics paying;
  paying.reward_frozen = 1.0;
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map(), paying);
  std::vector<double> phi(16, 1e306);
  phi[0] = 1e-3;
  const AnyValueFunction f =
      LinearValueFunction(FeatureMatrix::FromDense(16, 1, phi));
  Rng rng(19);
  const TransitionTable table = TabulateTransitions(
      CollectSamples(mdp, StochasticPolicy(16, 4), StateDistribution::kOnPolicy,
                     1000, 1, rng)
          .transitions());
  const TdResult result = RunFittedTd(mdp, table, f, FittedTdOptions());
  EXPECT_EQ(result.summary.termination, Termination::kDiverged);
  EXPECT_EQ(result.summary.iterations, 1);
  EXPECT_THAT(result.summary.message,
              HasSubstr("diverged: the projected Bellman residuals are not "
                        "finite after 1 outer step"));
}

TEST(FittedTdOptions, RejectsOutOfRangeSettings) {
  std::string error;
  FittedTdOptions options;
  options.num_threads = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("threads"));
  options = FittedTdOptions();
  options.loss_scale = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("loss scale"));
}

// ---------------------------------------------------------------------------
// Divergence and values beyond a double.

// A step size of 1e10 overshoots each target by a factor of about 1e10 per
// update, so theta leaves the range of a double within a few dozen updates:
// every feature kind, every state distribution and the buffer variant must
// stop with kDiverged, never report NaN values as an answer.
TEST(OnlineTdDivergence, AHugeStepSizeIsReportedAsDivergence) {
  const Mdp mdp = Lake4x4();
  const StochasticPolicy pi(mdp.num_states(), mdp.num_actions());
  ForEachSetting(
      {StateDistribution::kUniform, StateDistribution::kOnPolicy,
       StateDistribution::kReplay},
      [&](StateDistribution nu, const char* spec) {
        OnlineTdOptions options;
        options.state_distribution = nu;
        options.samples = 10000;
        options.step_size = 1e10;
        const TdResult result =
            RunOnlineTd(mdp, pi, Features(spec, mdp), options);
        EXPECT_EQ(result.summary.termination, Termination::kDiverged);
        EXPECT_FALSE(result.summary.answered());
        EXPECT_THAT(result.summary.message, HasSubstr("lower the step size"));
      });
  Rng rng(3);
  const ReplayBuffer buffer =
      CollectSamples(mdp, pi, StateDistribution::kUniform, 1000, 100, rng);
  OnlineTdOptions options;
  options.samples = 10000;
  options.step_size = 1e10;
  EXPECT_EQ(RunOnlineTdOnBuffer(mdp, buffer, Features("tabular", mdp), options)
                .summary.termination,
            Termination::kDiverged);
}

// A long run that diverges stops at the first check after it did (every
// kOnlineProgressSamples samples), not at the end.
TEST(OnlineTdDivergence, ALongRunStopsAtTheFirstCheckAfterDiverging) {
  const Mdp mdp = Lake4x4();
  OnlineTdOptions options;
  options.samples = 100 * kOnlineProgressSamples;
  options.step_size = 1e10;
  const TdResult result = RunOnlineTd(mdp, StochasticPolicy(16, 4),
                                      Features("tabular", mdp), options);
  EXPECT_EQ(result.summary.termination, Termination::kDiverged);
  EXPECT_EQ(result.samples, kOnlineProgressSamples);
}

TEST(TdRange, RewardsWhoseValuesOverflowAreRefusedByEveryMethod) {
  FrozenLakeDynamics huge;
  huge.reward_goal = 1.7e308;
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map(), huge);
  const StochasticPolicy pi(mdp.num_states(), mdp.num_actions());
  const AnyValueFunction f = Features("tabular", mdp);
  const TransitionTable table =
      ExpectedTransitions(mdp, pi, UniformOverNonTerminal(mdp));
  const auto refused = [](auto run) {
    try {
      run();
      ADD_FAILURE() << "expected InvalidInput";
    } catch (const InvalidInput& e) {
      EXPECT_THAT(e.what(), HasSubstr("the reward 1.7e+308"));
    }
  };
  refused([&] { RunOnlineTd(mdp, pi, f, OnlineTdOptions()); });
  refused([&] { RunFittedTd(mdp, table, f, FittedTdOptions()); });
  refused([&] { RunLstd(mdp, table, Linear(f), LstdOptions()); });
}

// Fitted TD squares its errors, so it keeps values below about 1e153, where
// LSTD, which does not, solves the same problem: by homogeneity (A does not
// depend on the rewards, b is linear in them) LSTD's answer for rewards
// scaled by c = 2^664 (about 1e200) is c times the unscaled one, exactly, as
// each product with a power of two is exact.
TEST(TdRange, FittedTdRefusesSquaresBeyondADoubleWhereLstdScalesExactly) {
  const double c = std::ldexp(1.0, 664);
  FrozenLakeDynamics scaled;
  scaled.reward_hole *= c;
  scaled.reward_goal *= c;
  const Mdp base = Lake4x4();
  const Mdp large = BuildFrozenLake(FrozenLake4x4Map(), scaled);
  const StochasticPolicy pi(16, 4);
  const std::vector<double> nu = UniformOverNonTerminal(base);
  const AnyValueFunction f = Features("tabular", base);
  const TdResult small_run = RunLstd(base, ExpectedTransitions(base, pi, nu),
                                     Linear(f), LstdOptions());
  const TdResult large_run = RunLstd(large, ExpectedTransitions(large, pi, nu),
                                     Linear(f), LstdOptions());
  ASSERT_TRUE(large_run.summary.converged()) << large_run.summary.message;
  for (int s = 0; s < 16; ++s) {
    EXPECT_EQ(large_run.values[s], c * small_run.values[s]) << "state " << s;
  }
  EXPECT_THROW(RunFittedTd(large, ExpectedTransitions(large, pi, nu), f,
                           FittedTdOptions()),
               InvalidInput);
}

// NaN values used to give a sup error of 0 (std::max drops NaN) and a bound
// that "holds".
TEST(AssessPredictionRange, NonFiniteValuesNeverHold) {
  const Mdp mdp = Lake4x4();
  const StochasticPolicy pi(16, 4);
  std::vector<double> values(16, 0.0);
  values[5] = std::numeric_limits<double>::quiet_NaN();
  const PredictionAssessment assessment =
      AssessPrediction(mdp, pi, values, UniformOverNonTerminal(mdp), kGamma);
  EXPECT_TRUE(std::isnan(assessment.sup_error));
  EXPECT_TRUE(std::isnan(assessment.bellman_error));
  EXPECT_FALSE(assessment.bound_holds);
}

// Finite values whose Bellman error over 1 - gamma exceeds a double: c is
// at least 5e307 (values of +-5e307 side by side), c / (1 - 0.9) is not a
// double. The bound is not checked, and so not said to hold.
TEST(AssessPredictionRange, ABoundBeyondADoubleIsNotCalledHolding) {
  const Mdp mdp = Lake4x4();
  const StochasticPolicy pi(16, 4);
  std::vector<double> values(16, 0.0);
  for (int s = 0; s < 16; ++s) {
    if (!mdp.is_terminal(s)) values[s] = s % 2 == 0 ? 5e307 : -5e307;
  }
  const PredictionAssessment assessment =
      AssessPrediction(mdp, pi, values, UniformOverNonTerminal(mdp), kGamma);
  EXPECT_TRUE(std::isfinite(assessment.sup_error));
  EXPECT_TRUE(std::isinf(assessment.bound));
  EXPECT_FALSE(assessment.bound_checked);
  EXPECT_FALSE(assessment.bound_holds);
}

TEST(ParseNames, ListTheChoicesOnError) {
  EXPECT_EQ(ParseStateDistribution("on-policy"), StateDistribution::kOnPolicy);
  EXPECT_EQ(ParseRegressionLoss("soft-l1"), RegressionLoss::kSoftL1);
  EXPECT_EQ(ParseStepSchedule("constant"), StepSchedule::kConstant);
  try {
    ParseRegressionLoss("cauchy");
    ADD_FAILURE();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("squared, huber, soft-l1"));
  }
}

}  // namespace
}  // namespace bellman
