#include "bellman/algorithms/learning/policy_gradient.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "bellman/algorithms/planning/sampling.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/mdp/policy.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// Parameters drawn uniformly in [-scale, scale]: a policy far from uniform
// but with every action possible.
std::vector<double> RandomTheta(int num_states, int num_actions, double scale,
                                uint64_t seed) {
  Rng rng(seed);
  std::vector<double> theta(static_cast<size_t>(num_states) * num_actions);
  for (double& value : theta) value = scale * (2.0 * UniformDouble(rng) - 1.0);
  return theta;
}

std::vector<Episode> SampleEpisodes(const Mdp& mdp,
                                    const StochasticPolicy& policy, int horizon,
                                    int count, uint64_t seed) {
  Rng rng(seed);
  std::vector<Episode> episodes;
  for (int k = 0; k < count; ++k) {
    episodes.push_back(SampleEpisode(mdp, policy, horizon, rng));
  }
  return episodes;
}

TEST(SoftmaxPolicyTest, RowsAreNormalisedAndStableForHugeParameters) {
  const std::vector<double> theta = {0.0, std::log(3.0), 1000.0, 1000.0};
  const StochasticPolicy policy = SoftmaxPolicy(theta, 2, 2);
  // exp(0) : exp(log 3) = 1 : 3; equal parameters share equally even where
  // exp(1000) overflows.
  EXPECT_NEAR(policy.probability(0, 0), 0.25, 1e-15);
  EXPECT_NEAR(policy.probability(0, 1), 0.75, 1e-15);
  EXPECT_DOUBLE_EQ(policy.probability(1, 0), 0.5);
  EXPECT_DOUBLE_EQ(policy.probability(1, 1), 0.5);
}

TEST(SoftmaxPolicyTest, RejectsWrongSizesAndNonFiniteParameters) {
  EXPECT_THROW(SoftmaxPolicy(std::vector<double>(3, 0.0), 2, 2), InvalidInput);
  EXPECT_THROW(SoftmaxPolicy(std::vector<double>{0.0, NAN}, 1, 2),
               InvalidInput);
}

TEST(ExactPolicyGradientTest, CorridorHasTheClosedForm) {
  // One action: J = 1 once the horizon covers the n - 1 steps to the end, 0
  // before; the gradient of a single-action softmax is 0.
  const Mdp mdp = testing::Corridor(5);
  const StochasticPolicy policy(5, 1);
  EXPECT_DOUBLE_EQ(ComputeExactPolicyGradient(mdp, policy, 3).objective, 0.0);
  const ExactPolicyGradient exact = ComputeExactPolicyGradient(mdp, policy, 4);
  EXPECT_DOUBLE_EQ(exact.objective, 1.0);
  for (const double g : exact.gradient_s_a) EXPECT_EQ(g, 0.0);
  // d_t is the point mass on state t.
  for (int t = 0; t < 4; ++t) {
    EXPECT_DOUBLE_EQ(exact.state_distribution_t_s[t * 5 + t], 1.0);
  }
}

TEST(ExactPolicyGradientTest, RejectsBadHorizonDiscountAndPolicy) {
  const Mdp mdp = testing::RandomMdp(4, 2, 2, 1, 7);
  const StochasticPolicy policy(4, 2);
  EXPECT_THROW(ComputeExactPolicyGradient(mdp, policy, 0), InvalidInput);
  EXPECT_THROW(ComputeExactPolicyGradient(mdp, policy, 3, 1.5), InvalidInput);
  EXPECT_THROW(ComputeExactPolicyGradient(mdp, StochasticPolicy(3, 2), 3),
               InvalidInput);
  EXPECT_THROW(ComputeFiniteHorizonOptimum(mdp, -1), InvalidInput);
}

TEST(FiniteHorizonOptimumTest, NoPolicyBeatsItAndADeterministicOneMeetsIt) {
  // With a single step left the optimum is max_a r(s, a); over longer
  // horizons no random softmax policy may exceed it.
  const Mdp mdp = testing::RandomMdp(6, 3, 3, 1, 11);
  const FiniteHorizonOptimum one_step = ComputeFiniteHorizonOptimum(mdp, 1);
  for (int s = 0; s < 6; ++s) {
    double best = mdp.is_terminal(s) ? 0.0 : -1e300;
    for (int a = 0; a < 3 && !mdp.is_terminal(s); ++a) {
      best = std::max(best, mdp.expected_reward(s, a));
    }
    EXPECT_NEAR(one_step.values[s], best, 1e-15);
  }
  const FiniteHorizonOptimum optimum = ComputeFiniteHorizonOptimum(mdp, 8);
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const StochasticPolicy policy =
        SoftmaxPolicy(RandomTheta(6, 3, 3.0, seed), 6, 3);
    EXPECT_LE(ComputeExactPolicyGradient(mdp, policy, 8).objective,
              optimum.objective + 1e-12);
  }
}

TEST(EstimatePolicyGradientTest, RejectsTooFewEpisodesAndMisfitBaselines) {
  const Mdp mdp = testing::RandomMdp(4, 2, 2, 1, 3);
  const StochasticPolicy policy(4, 2);
  const std::vector<Episode> episodes = SampleEpisodes(mdp, policy, 5, 4, 1);
  EXPECT_THROW(EstimatePolicyGradient(mdp, policy, std::span(episodes).first(1),
                                      GradientEstimator::kRewardToGo),
               InvalidInput);
  const std::vector<double> three_values(3, 0.0);
  try {
    EstimatePolicyGradient(mdp, policy, episodes, GradientEstimator::kBaseline,
                           Baseline::StateValues(three_values));
    FAIL() << "a baseline of 3 values was accepted for 4 states";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("one per state"));
  }
}

TEST(PolicyGradientOptionsTest, NamesTheViolatedConstraint) {
  const auto error_of =
      [](const std::function<void(PolicyGradientOptions&)>& change) {
        PolicyGradientOptions options;
        change(options);
        std::string error;
        EXPECT_FALSE(options.IsValid(&error));
        return error;
      };
  EXPECT_THAT(error_of([](auto& o) { o.horizon = 0; }), HasSubstr("horizon"));
  EXPECT_THAT(error_of([](auto& o) { o.episodes_per_step = 1; }),
              HasSubstr("episodes per step"));
  EXPECT_THAT(error_of([](auto& o) { o.step_size = 0.0; }),
              HasSubstr("step size"));
  EXPECT_THAT(error_of([](auto& o) { o.step_decay = -1.0; }),
              HasSubstr("step decay"));
  EXPECT_THAT(error_of([](auto& o) { o.gamma = 0.0; }), HasSubstr("gamma"));
  EXPECT_THAT(
      error_of([](auto& o) { o.baseline = BaselineSource::kStateValues; }),
      HasSubstr("needs its values"));
  std::string error;
  EXPECT_TRUE(PolicyGradientOptions().IsValid(&error)) << error;
}

TEST(PolicyGradientOptionsTest, EstimatorAndAscentNamesRoundTrip) {
  for (const std::string& name : GradientEstimatorNames()) {
    EXPECT_EQ(GradientEstimatorName(ParseGradientEstimator(name)), name);
  }
  for (const std::string& name : AscentNames()) {
    EXPECT_EQ(AscentName(ParseAscent(name)), name);
  }
  EXPECT_THROW(ParseGradientEstimator("reinforce"), InvalidInput);
  EXPECT_THROW(ParseAscent("adam"), InvalidInput);
}

// Every ascent improves the 4x4 lake from the uniform policy; the oracle is
// the exact J of the start and end policies and the finite-horizon optimum,
// which no policy may exceed. Seeded; 300 steps of 20 episodes take ~0.1 s.
// A step of 1e308 without a step limit takes theta beyond a double within a
// few steps (each natural step is 1e308 times an advantage over pi). The run
// stops there with kDiverged, keeping the last finite policy.
TEST(TrainPolicyGradientTest, AStepBeyondADoubleIsDivergence) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  PolicyGradientOptions options;
  options.horizon = 30;
  options.episodes_per_step = 10;
  options.iterations = 100;
  options.step_size = 1e308;
  options.step_limit = 0.0;
  const PolicyGradientResult result = TrainPolicyGradient(mdp, options);
  EXPECT_EQ(result.summary.termination, Termination::kDiverged);
  EXPECT_THAT(result.summary.message,
              HasSubstr("diverged: the parameters are not finite after"));
  EXPECT_THAT(result.summary.message, HasSubstr("lower the step size"));
  EXPECT_LT(result.summary.iterations, options.iterations);
  EXPECT_EQ(result.learning_curve.size(),
            static_cast<size_t>(result.summary.iterations));
  EXPECT_TRUE(std::isnan(result.exact_objective));
  for (int s = 0; s < 16; ++s) {
    for (const double p : result.policy.row(s)) EXPECT_TRUE(std::isfinite(p));
  }
}

// An estimate sums 2 H K values' worth (H = 100 steps of K = 40 episodes)
// before it divides by K: rewards of 1e300 fit, 1e305 (returns up to 1e307)
// do not, and are refused before any episode, naming the horizon.
TEST(TrainPolicyGradientTest, RewardsWhoseGradientSumsOverflowAreRefused) {
  FrozenLakeDynamics large;
  large.reward_goal = 1e300;
  PolicyGradientOptions options;
  options.iterations = 2;
  EXPECT_NO_THROW(
      TrainPolicyGradient(BuildFrozenLake(FrozenLake4x4Map(), large), options));
  large.reward_goal = 1e305;
  try {
    TrainPolicyGradient(BuildFrozenLake(FrozenLake4x4Map(), large), options);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("with H = 100"));
  }
}

TEST(TrainPolicyGradientTest, EveryAscentImprovesTheSmallLake) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const double optimum = ComputeFiniteHorizonOptimum(mdp, 30).objective;
  const double uniform =
      ComputeExactPolicyGradient(mdp, StochasticPolicy(16, 4), 30).objective;
  for (const Ascent ascent :
       {Ascent::kPlain, Ascent::kPerVisit, Ascent::kNatural}) {
    SCOPED_TRACE(AscentName(ascent));
    PolicyGradientOptions options;
    options.horizon = 30;
    options.episodes_per_step = 20;
    options.iterations = 300;
    options.ascent = ascent;
    options.exact_objective_every = 100;
    const PolicyGradientResult result = TrainPolicyGradient(mdp, options);
    ASSERT_EQ(result.learning_curve.size(), 301u);
    EXPECT_DOUBLE_EQ(result.learning_curve.front().exact_objective, uniform);
    EXPECT_TRUE(std::isnan(result.learning_curve[1].exact_objective));
    EXPECT_EQ(result.learning_curve.back().iteration, 300);
    EXPECT_GT(result.exact_objective, uniform + 0.5 * (optimum - uniform));
    EXPECT_LE(result.exact_objective, optimum + 1e-12);
    EXPECT_EQ(result.summary.iterations, 300);
  }
}

// On a model whose best action is unavailable in half the states: the
// policy never gives an unavailable action any probability, and training
// climbs most of the way from the uniform policy over the available actions
// to the optimum over them, which backward induction in the test gives (it
// shares no code with ComputeFiniteHorizonOptimum, and agrees with it).
TEST(TrainPolicyGradientTest, LearnsOverTheAvailableActionsOnly) {
  const Mdp mdp = testing::RandomMaskedMdp(8, 3, 3, 1, 21);
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  constexpr int kHorizon = 10;
  std::vector<double> v(S, 0.0), later(S, 0.0);
  for (int t = kHorizon; t-- > 0;) {
    for (int s = 0; s < S; ++s) {
      double best =
          mdp.is_terminal(s) ? 0.0 : -std::numeric_limits<double>::infinity();
      for (int a = 0; a < A && !mdp.is_terminal(s); ++a) {
        if (!mdp.is_available(s, a)) continue;
        const int64_t row = mdp.row(s, a);
        double q = 0.0;
        for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
             ++k) {
          q += mdp.probabilities()[k] *
               (mdp.rewards()[k] + later[mdp.next_states()[k]]);
        }
        best = std::max(best, q);
      }
      v[s] = best;
    }
    later = v;
  }
  double optimum = 0.0;
  for (int s = 0; s < S; ++s) optimum += mdp.start_distribution()[s] * v[s];
  EXPECT_NEAR(ComputeFiniteHorizonOptimum(mdp, kHorizon).objective, optimum,
              1e-12);
  const double uniform = ComputeExactPolicyGradient(
                             mdp, UniformOverAvailableActions(mdp), kHorizon)
                             .objective;
  PolicyGradientOptions options;
  options.horizon = kHorizon;
  options.iterations = 1000;
  options.exact_objective_every = 0;
  const PolicyGradientResult result = TrainPolicyGradient(mdp, options);
  ASSERT_FALSE(result.summary.termination == Termination::kDiverged);
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      if (!mdp.is_available(s, a))
        EXPECT_EQ(result.policy.probability(s, a), 0.0);
    }
  }
  EXPECT_NO_THROW(result.policy.Validate(mdp));
  const double learned =
      ComputeExactPolicyGradient(mdp, result.policy, kHorizon).objective;
  EXPECT_GT(learned, uniform + 0.5 * (optimum - uniform));
  EXPECT_LE(learned, optimum + 1e-12);
}

// The default training (step limit, natural ascent, exact V_t baseline) on
// the 4x4 lake with H = 30 and 2000 steps, for several seeds: every seed
// ends within 20% of the finite-horizon optimum (seeds 1-10 end 13-17% below
// it, where the slower climb of this lake's narrow path has got to; the 8x8
// lake's 5% is measured in bench/README.md). 0.12 s a seed.
TEST(TrainPolicyGradientTest, DefaultsReachTheStatedGapAcrossSeeds) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const double optimum = ComputeFiniteHorizonOptimum(mdp, 30).objective;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE(seed);
    PolicyGradientOptions options;
    options.horizon = 30;
    options.iterations = 2000;
    options.exact_objective_every = 0;
    options.seed = seed;
    const PolicyGradientResult result = TrainPolicyGradient(mdp, options);
    const double learned =
        ComputeExactPolicyGradient(mdp, result.policy, 30).objective;
    EXPECT_GT(learned, 0.8 * optimum);
    EXPECT_LE(learned, optimum + 1e-12);
  }
}

// A baseline from samples alone trains too: the oracle is the exact J of the
// start and end policies and the optimum, as above.
TEST(TrainPolicyGradientTest, TdBaselineImprovesTheSmallLake) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const double optimum = ComputeFiniteHorizonOptimum(mdp, 30).objective;
  const double uniform =
      ComputeExactPolicyGradient(mdp, StochasticPolicy(16, 4), 30).objective;
  PolicyGradientOptions options;
  options.horizon = 30;
  options.iterations = 300;
  options.episodes_per_step = 20;
  options.baseline = BaselineSource::kTd;
  options.exact_objective_every = 300;
  const PolicyGradientResult result = TrainPolicyGradient(mdp, options);
  EXPECT_GT(result.exact_objective, uniform + 0.5 * (optimum - uniform));
  EXPECT_LE(result.exact_objective, optimum + 1e-12);
}

TEST(TrainPolicyGradientTest, SameSeedSameRun) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  PolicyGradientOptions options;
  options.horizon = 20;
  options.iterations = 20;
  const PolicyGradientResult first = TrainPolicyGradient(mdp, options);
  const PolicyGradientResult second = TrainPolicyGradient(mdp, options);
  EXPECT_EQ(first.theta_s_a, second.theta_s_a);
  options.seed = 2;
  EXPECT_NE(TrainPolicyGradient(mdp, options).theta_s_a, first.theta_s_a);
}

// The policy-gradient claims of docs/theory.md, each test named there.

// Two-sided normal quantile for a per-comparison false-failure probability
// of 5.7e-7; with at most 200 comparisons in a test, Bonferroni bounds the
// chance that a correct estimator fails the test by 1.2e-4.
constexpr double kStandardErrors = 5.0;

// A random MDP whose start distribution is spread over every state, so that
// each term of the theory is exercised from more than one start.
Mdp RandomMdpWithSpreadStart(int num_states, int num_actions, uint64_t seed) {
  const Mdp base = testing::RandomMdp(num_states, num_actions, 3, 1, seed);
  MdpBuilder builder(num_states, num_actions);
  for (int a = 0; a < num_actions; ++a) {
    for (int s = 0; s < num_states; ++s) {
      const int64_t row = base.row(s, a);
      for (int32_t k = base.row_offsets()[row]; k < base.row_offsets()[row + 1];
           ++k) {
        builder.AddTransition(s, a, base.next_states()[k],
                              base.probabilities()[k], base.rewards()[k]);
      }
    }
  }
  for (int s = 0; s < num_states; ++s) {
    if (base.is_terminal(s)) builder.SetTerminal(s);
  }
  builder.SetStartDistribution(
      std::vector<double>(num_states, 1.0 / num_states));
  return std::move(builder).Build();
}

// Every trajectory tau = (s_1, a_1, ..., s_H, a_H) of the course, with
// P(tau) = rho(s_1) prod_t pi(a_t|s_t) prod_{t<H} P(s_{t+1}|s_t, a_t) and
// R(tau) = sum_t r(s_t, a_t); a trajectory that enters a terminal state ends
// there. Calls visit(P(tau), R(tau)).
void EnumerateTrajectories(const Mdp& mdp, const StochasticPolicy& policy,
                           int horizon,
                           const std::function<void(double, double)>& visit) {
  const std::function<void(int, int, double, double)> extend =
      [&](int s, int t, double likelihood, double total) {
        if (t == horizon || mdp.is_terminal(s)) {
          visit(likelihood, total);
          return;
        }
        for (int a = 0; a < mdp.num_actions(); ++a) {
          const double with_action = likelihood * policy.probability(s, a);
          const double reward = total + mdp.expected_reward(s, a);
          if (t + 1 == horizon) {
            visit(with_action, reward);
            continue;
          }
          const int64_t row = mdp.row(s, a);
          for (int32_t k = mdp.row_offsets()[row];
               k < mdp.row_offsets()[row + 1]; ++k) {
            extend(mdp.next_states()[k], t + 1,
                   with_action * mdp.probabilities()[k], reward);
          }
        }
      };
  for (int s = 0; s < mdp.num_states(); ++s) {
    const double rho = mdp.start_distribution()[s];
    if (rho > 0.0) extend(s, 0, rho, 0.0);
  }
}

TEST(PolicyGradientTheory, TrajectoryLikelihoodSumsToOne) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    const Mdp mdp = RandomMdpWithSpreadStart(4, 2, seed);
    const StochasticPolicy policy =
        SoftmaxPolicy(RandomTheta(4, 2, 2.0, seed), 4, 2);
    const int horizon = 4;  // at most 4 * (2 * 3)^4 ~ 5000 trajectories
    double total_likelihood = 0.0;
    double expected_return = 0.0;
    int count = 0;
    EnumerateTrajectories(mdp, policy, horizon, [&](double p, double r) {
      total_likelihood += p;
      expected_return += p * r;
      ++count;
    });
    EXPECT_GT(count, 100);
    // Sums of a few thousand products of numbers in [0, 1]: rounding only.
    EXPECT_NEAR(total_likelihood, 1.0, 1e-12);
    EXPECT_NEAR(expected_return,
                ComputeExactPolicyGradient(mdp, policy, horizon).objective,
                1e-12);
  }
}

// Central differences of the exact J: the error is h^2/6 J''' (~1e-10 for
// h = 1e-5 and third derivatives of order H^3 max|r|) plus rounding of
// eps |J| / h ~ 1e-11, so 1e-7 leaves a wide margin and still catches a
// wrong sign, weight or time index (errors of order 1e-2 and more).
TEST(PolicyGradientTheory, ExactGradientMatchesFiniteDifferences) {
  struct Case {
    Mdp mdp;
    int horizon;
    double gamma;
  };
  std::vector<Case> cases;
  cases.push_back({RandomMdpWithSpreadStart(6, 3, 5), 7, 1.0});
  cases.push_back({RandomMdpWithSpreadStart(6, 3, 6), 7, 0.9});
  cases.push_back({BuildFrozenLake(FrozenLake4x4Map()), 12, 1.0});
  // The softmax over available actions only: an unavailable action's
  // parameter changes nothing, so its gradient is 0 both ways.
  cases.push_back({testing::RandomMaskedMdp(6, 3, 3, 1, 9), 7, 0.9});
  for (const Case& c : cases) {
    const int S = c.mdp.num_states();
    const int A = c.mdp.num_actions();
    const std::span<const uint8_t> available = c.mdp.availability();
    std::vector<double> theta = RandomTheta(S, A, 1.0, 17);
    const ExactPolicyGradient exact = ComputeExactPolicyGradient(
        c.mdp, SoftmaxPolicy(theta, S, A, available), c.horizon, c.gamma);
    const double h = 1e-5;
    for (size_t i = 0; i < theta.size(); ++i) {
      const double saved = theta[i];
      theta[i] = saved + h;
      const double up =
          ComputeExactPolicyGradient(
              c.mdp, SoftmaxPolicy(theta, S, A, available), c.horizon, c.gamma)
              .objective;
      theta[i] = saved - h;
      const double down =
          ComputeExactPolicyGradient(
              c.mdp, SoftmaxPolicy(theta, S, A, available), c.horizon, c.gamma)
              .objective;
      theta[i] = saved;
      EXPECT_NEAR(exact.gradient_s_a[i], (up - down) / (2.0 * h), 1e-7)
          << "component " << i << " of a " << S << "-state model";
    }
  }
}

// Each estimator's mean over K episodes against the exact gradient, per
// component, within kStandardErrors standard errors sqrt(variance / K) (the
// CLT: K = 20000 episodes). A component with zero sample variance (a
// terminal state's row) must be exact.
void ExpectWithinConfidenceInterval(const GradientEstimate& estimate,
                                    const std::vector<double>& expected) {
  SCOPED_TRACE(GradientEstimatorName(estimate.estimator));
  for (size_t i = 0; i < expected.size(); ++i) {
    const double standard_error =
        std::sqrt(estimate.variance_s_a[i] / estimate.episodes);
    EXPECT_NEAR(estimate.mean_s_a[i], expected[i],
                kStandardErrors * standard_error + 1e-12)
        << "component " << i;
  }
}

TEST(PolicyGradientTheory, EstimatorsAreUnbiased) {
  struct Case {
    Mdp mdp;
    int horizon;
  };
  std::vector<Case> cases;
  cases.push_back({RandomMdpWithSpreadStart(5, 2, 21), 6});
  cases.push_back({BuildFrozenLake(FrozenLake4x4Map()), 10});
  const int K = 20000;
  // 3 estimators plus a state-only baseline over 10 + 64 components: 296
  // comparisons, so the Bonferroni bound is 1.7e-4.
  for (const Case& c : cases) {
    const int S = c.mdp.num_states();
    const int A = c.mdp.num_actions();
    const StochasticPolicy policy =
        SoftmaxPolicy(RandomTheta(S, A, 1.0, 23), S, A);
    const ExactPolicyGradient exact =
        ComputeExactPolicyGradient(c.mdp, policy, c.horizon);
    const std::vector<Episode> episodes =
        SampleEpisodes(c.mdp, policy, c.horizon, K, 29);
    ExpectWithinConfidenceInterval(
        EstimatePolicyGradient(c.mdp, policy, episodes,
                               GradientEstimator::kFullReturn),
        exact.gradient_s_a);
    ExpectWithinConfidenceInterval(
        EstimatePolicyGradient(c.mdp, policy, episodes,
                               GradientEstimator::kRewardToGo),
        exact.gradient_s_a);
    ExpectWithinConfidenceInterval(
        EstimatePolicyGradient(c.mdp, policy, episodes,
                               GradientEstimator::kBaseline,
                               Baseline::TimeValues(exact.values_t_s, S)),
        exact.gradient_s_a);
    const std::vector<double> arbitrary = RandomTheta(S, 1, 5.0, 31);
    ExpectWithinConfidenceInterval(
        EstimatePolicyGradient(c.mdp, policy, episodes,
                               GradientEstimator::kBaseline,
                               Baseline::StateValues(arbitrary)),
        exact.gradient_s_a);
  }
}

// The baseline learned by TD (LSTD, tabular) from episodes independent of
// those it is applied to is unbiased (eq. 7): the CI of
// ExpectWithinConfidenceInterval, K = 20000, 10 + 64 components (Bonferroni
// bound 1.3e-4 for the test).
TEST(PolicyGradientTheory, TdBaselineIsUnbiased) {
  struct Case {
    Mdp mdp;
    int horizon;
    double gamma;
  };
  std::vector<Case> cases;
  cases.push_back({RandomMdpWithSpreadStart(5, 2, 21), 6, 1.0});
  cases.push_back({BuildFrozenLake(FrozenLake4x4Map()), 10, 0.9});
  for (const Case& c : cases) {
    const int S = c.mdp.num_states();
    const int A = c.mdp.num_actions();
    const StochasticPolicy policy =
        SoftmaxPolicy(RandomTheta(S, A, 1.0, 23), S, A);
    const std::vector<double> learned = LearnTdBaseline(
        c.mdp, SampleEpisodes(c.mdp, policy, c.horizon, 2000, 101), c.horizon,
        c.gamma);
    const ExactPolicyGradient exact =
        ComputeExactPolicyGradient(c.mdp, policy, c.horizon, c.gamma);
    ExpectWithinConfidenceInterval(
        EstimatePolicyGradient(
            c.mdp, policy, SampleEpisodes(c.mdp, policy, c.horizon, 20000, 29),
            GradientEstimator::kBaseline, Baseline::StateValues(learned),
            c.gamma),
        exact.gradient_s_a);
  }
}

// gamma = 0.9 and H = 60 on the 4x4 lake: gamma^60 < 0.002, so the value to
// go of every step but the last few is V^pi of the discounted problem, the
// fixed point tabular LSTD learns from 5000 episodes. A baseline near it
// removes the state's part of each weight, which reward-to-go keeps (large on
// this lake, -1 for every hole entered). Sample total variances on K = 4000
// episodes are within a few percent of their expectations, so a factor of
// 1.2 is a safe margin.
TEST(PolicyGradientTheory, TdBaselineHasLessVarianceThanRewardToGo) {
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  const int S = mdp.num_states();
  const int horizon = 60;
  const double gamma = 0.9;
  const StochasticPolicy policy =
      SoftmaxPolicy(RandomTheta(S, 4, 1.0, 71), S, 4);
  const std::vector<double> learned = LearnTdBaseline(
      mdp, SampleEpisodes(mdp, policy, horizon, 5000, 73), horizon, gamma);
  const std::vector<Episode> episodes =
      SampleEpisodes(mdp, policy, horizon, 4000, 79);
  const double to_go =
      EstimatePolicyGradient(mdp, policy, episodes,
                             GradientEstimator::kRewardToGo, {}, gamma)
          .total_variance;
  const double with_td =
      EstimatePolicyGradient(mdp, policy, episodes,
                             GradientEstimator::kBaseline,
                             Baseline::StateValues(learned), gamma)
          .total_variance;
  EXPECT_GT(to_go, 1.2 * with_td) << to_go << " vs " << with_td;
}

// Eq. 7: E[sum_t grad log pi(a_t|s_t) V(s_t)] = 0 for a V of the state alone.
// By the model, term (s, b) is sum_t d_t(s) V(s) sum_a pi(a|s) ([a = b] -
// pi(b|s)); by Monte Carlo, the baseline estimator on episodes whose rewards
// are zeroed is minus the term's sample mean.
TEST(PolicyGradientTheory, BaselineTermHasZeroMean) {
  const Mdp mdp = RandomMdpWithSpreadStart(6, 3, 41);
  const int S = 6;
  const int A = 3;
  const int horizon = 8;
  const StochasticPolicy policy =
      SoftmaxPolicy(RandomTheta(S, A, 2.0, 43), S, A);
  const std::vector<double> values = RandomTheta(S, 1, 10.0, 47);
  const ExactPolicyGradient exact =
      ComputeExactPolicyGradient(mdp, policy, horizon);
  for (int s = 0; s < S; ++s) {
    for (int b = 0; b < A; ++b) {
      double term = 0.0;
      for (int t = 0; t < horizon; ++t) {
        double expected_score = 0.0;
        for (int a = 0; a < A; ++a) {
          expected_score += policy.probability(s, a) *
                            ((a == b ? 1.0 : 0.0) - policy.probability(s, b));
        }
        term += exact.state_distribution_t_s[t * S + s] * values[s] *
                expected_score;
      }
      // Sums of terms of size <= 10 H: rounding at 1e-13 at most.
      EXPECT_NEAR(term, 0.0, 1e-13);
    }
  }
  std::vector<Episode> episodes =
      SampleEpisodes(mdp, policy, horizon, 20000, 53);
  for (Episode& episode : episodes) {
    std::fill(episode.rewards.begin(), episode.rewards.end(), 0.0);
  }
  const GradientEstimate term = EstimatePolicyGradient(
      mdp, policy, episodes, GradientEstimator::kBaseline,
      Baseline::StateValues(values));
  ExpectWithinConfidenceInterval(term, std::vector<double>(S * A, 0.0));
  // Not a vacuous check: the per-episode term does vary.
  EXPECT_GT(term.total_variance, 1.0);
}

// A chain of `length` positions in two lanes: state 2 i + l is position i in
// lane l; every action moves to position i + 1 in a lane drawn by a fair coin,
// paying +1 for lane 1 and -1 for lane 0 while i < noisy_until (pure noise,
// whatever the action), then, from there on, 1 for action 0 and 0 for action
// 1. The last position is terminal.
Mdp NoisyThenRewardingChain(int length, int noisy_until) {
  const int S = 2 * length;
  MdpBuilder builder(S, 2);
  for (int a = 0; a < 2; ++a) {
    for (int i = 0; i + 1 < length; ++i) {
      for (int lane = 0; lane < 2; ++lane) {
        for (int next_lane = 0; next_lane < 2; ++next_lane) {
          const double reward = i < noisy_until ? (next_lane == 1 ? 1.0 : -1.0)
                                                : (a == 0 ? 1.0 : 0.0);
          builder.AddTransition(2 * i + lane, a, 2 * (i + 1) + next_lane, 0.5,
                                reward);
        }
      }
    }
  }
  builder.SetTerminal(S - 2);
  builder.SetTerminal(S - 1);
  std::vector<double> start(S, 0.0);
  start[0] = start[1] = 0.5;
  builder.SetStartDistribution(start);
  return std::move(builder).Build();
}

// Why the order must hold here. Full return: every score term carries the
// noise of all 10 early coins (variance 10) and the other steps' rewards.
// Reward-to-go: the steps after the noise carry none of it. Exact baseline:
// what is left is the deviation of the actual reward-to-go from V_t, made of
// the later actions' rewards alone. Each removes a variance of the order of
// the one left, so the expected totals differ by factors well above the 1.2
// asserted, while with K = 4000 episodes a sample total variance is within a
// few percent of its expectation.
TEST(PolicyGradientTheory, VarianceOrderingOnConstructedCase) {
  const Mdp mdp = NoisyThenRewardingChain(/*length=*/21, /*noisy_until=*/10);
  const int S = mdp.num_states();
  const int horizon = 20;
  const StochasticPolicy policy(S, 2);
  const ExactPolicyGradient exact =
      ComputeExactPolicyGradient(mdp, policy, horizon);
  const std::vector<Episode> episodes =
      SampleEpisodes(mdp, policy, horizon, 4000, 61);
  const double full = EstimatePolicyGradient(mdp, policy, episodes,
                                             GradientEstimator::kFullReturn)
                          .total_variance;
  const double to_go = EstimatePolicyGradient(mdp, policy, episodes,
                                              GradientEstimator::kRewardToGo)
                           .total_variance;
  const double with_baseline =
      EstimatePolicyGradient(mdp, policy, episodes,
                             GradientEstimator::kBaseline,
                             Baseline::TimeValues(exact.values_t_s, S))
          .total_variance;
  EXPECT_GT(full, 1.2 * to_go);
  EXPECT_GT(to_go, 1.2 * with_baseline);
}

// Rewards with a persistent part: a lane l drawn once at the start pays
// 2 l - 1 on every step, plus an independent fair +-1 coin per step. Then
// R(tau) = H (2 l - 1) + (sum of H coins) and, the two parts independent,
// Var R = H^2 + H exactly: the H^2 comes from the covariances of eq. 4
// (Cov(r_i, r_j) = 1 for i != j), the H from the variances.
Mdp PersistentLaneChain() {
  // State 2 l + c: lane l, last coin c. One action.
  MdpBuilder builder(4, 1);
  for (int lane = 0; lane < 2; ++lane) {
    for (int coin = 0; coin < 2; ++coin) {
      for (int next_coin = 0; next_coin < 2; ++next_coin) {
        builder.AddTransition(2 * lane + coin, 0, 2 * lane + next_coin, 0.5,
                              (2.0 * lane - 1.0) + (2.0 * next_coin - 1.0));
      }
    }
  }
  builder.SetStartDistribution(std::vector<double>(4, 0.25));
  return std::move(builder).Build();
}

TEST(PolicyGradientTheory, ReturnVarianceGrowsLikeHorizonSquared) {
  const Mdp mdp = PersistentLaneChain();
  const StochasticPolicy policy(4, 1);
  const int K = 20000;
  std::vector<double> log_horizon;
  std::vector<double> log_variance;
  for (const int horizon : {5, 10, 20, 40, 80}) {
    SCOPED_TRACE(horizon);
    const std::vector<Episode> episodes =
        SampleEpisodes(mdp, policy, horizon, K, 67 + horizon);
    double mean = 0.0;
    for (const Episode& episode : episodes) mean += TotalReturn(episode);
    mean /= K;
    double m2 = 0.0;
    double m4 = 0.0;
    for (const Episode& episode : episodes) {
      const double deviation = TotalReturn(episode) - mean;
      m2 += deviation * deviation;
      m4 += deviation * deviation * deviation * deviation;
    }
    const double variance = m2 / (K - 1);
    m4 /= K;
    // The sample variance's standard error is sqrt((mu_4 - sigma^4) / K).
    const double standard_error =
        std::sqrt(std::max(m4 - variance * variance, 0.0) / K);
    const double h = horizon;
    EXPECT_NEAR(variance, h * h + h, kStandardErrors * standard_error);
    log_horizon.push_back(std::log(h));
    log_variance.push_back(std::log(variance));
  }
  // Least-squares slope of log Var against log H. Exactly, log(H^2 + H) has
  // slope 2 - 1/(H + 1): from 1.83 at H = 5 to 1.99 at 80, 1.94 fitted.
  const double n = log_horizon.size();
  double mean_x = 0.0, mean_y = 0.0;
  for (size_t i = 0; i < log_horizon.size(); ++i) {
    mean_x += log_horizon[i] / n;
    mean_y += log_variance[i] / n;
  }
  double sxy = 0.0, sxx = 0.0;
  for (size_t i = 0; i < log_horizon.size(); ++i) {
    sxy += (log_horizon[i] - mean_x) * (log_variance[i] - mean_y);
    sxx += (log_horizon[i] - mean_x) * (log_horizon[i] - mean_x);
  }
  EXPECT_NEAR(sxy / sxx, 1.94, 0.05);
}

}  // namespace
}  // namespace bellman
