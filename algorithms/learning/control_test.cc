#include "bellman/algorithms/learning/control.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

TEST(ControlMethodsTest, TableNamesEveryMethodOnce) {
  EXPECT_EQ(
      ControlMethodNames(),
      (std::vector<std::string>{"q-learning", "sarsa", "expected-sarsa"}));
  for (const ControlMethodInfo& info : ControlMethods()) {
    EXPECT_EQ(ParseControlMethod(info.name), info.method);
    EXPECT_STREQ(ControlMethodName(info.method), info.name);
  }
  try {
    ParseControlMethod("td-lambda");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "unknown control method 'td-lambda'; available: q-learning, "
                 "sarsa, expected-sarsa");
  }
}

TEST(ControlSchedulesTest, FollowTheirFormulas) {
  EpsilonSchedule epsilon;
  epsilon.start = 1.0;
  epsilon.end = 0.1;
  epsilon.steps = 100.0;
  epsilon.decay = EpsilonDecay::kConstant;
  EXPECT_EQ(epsilon.At(1000), 1.0);
  epsilon.decay = EpsilonDecay::kLinear;
  EXPECT_DOUBLE_EQ(epsilon.At(50), 0.55);
  EXPECT_DOUBLE_EQ(epsilon.At(500), 0.1);
  epsilon.decay = EpsilonDecay::kExponential;
  EXPECT_DOUBLE_EQ(epsilon.At(100), 0.1 + 0.9 * std::exp(-1.0));
  // pymdptoolbox's QLearning: epsilon 1 / log(t + 2), alpha 1 / sqrt(t + 2).
  epsilon.custom = [](int64_t t) {
    return std::min(1.0, 1.0 / std::log(static_cast<double>(t) + 2.0));
  };
  EXPECT_DOUBLE_EQ(epsilon.At(8), 1.0 / std::log(10.0));
  LearningRateSchedule alpha;
  alpha.rule = LearningRateRule::kSteps;
  alpha.scale = 1.0;
  alpha.offset = 2.0;
  alpha.power = 0.5;
  EXPECT_DOUBLE_EQ(alpha.At(7, 1), 1.0 / 3.0);
  alpha.rule = LearningRateRule::kVisits;
  alpha.offset = 0.0;
  alpha.power = 1.0;
  EXPECT_DOUBLE_EQ(alpha.At(7, 4), 0.25);
  alpha.rule = LearningRateRule::kConstant;
  alpha.scale = 0.1;
  EXPECT_DOUBLE_EQ(alpha.At(7, 4), 0.1);
  std::string error;
  alpha.rule = LearningRateRule::kSteps;
  EXPECT_FALSE(alpha.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("offset > 0"));
}

// At gamma = 0 the target is the reward alone, and with alpha = 1 / n(s, a)
// every method's Q(s, a) is the sample mean of the n(s, a) rewards drawn
// from (s, a). So |Q(s, a) - r(s, a)| is a mean's error: below 4.5 standard
// deviations sigma(s, a) / sqrt(n) for every pair at once with probability
// 1 - 15 x 7e-6 by the central limit theorem (15 pairs of about 3000
// draws each). sigma comes from the model, independently of the learner.
TEST(ControlTest, AtGammaZeroQIsTheMeanRewardWithinItsStandardError) {
  const Mdp mdp = testing::RandomMdp(6, 3, 3, 1, 5);
  for (const ControlMethodInfo& info : ControlMethods()) {
    SCOPED_TRACE(info.name);
    ControlOptions options;
    options.method = info.method;
    options.gamma = 0.0;
    options.steps = 50000;
    options.start = EpisodeStart::kExploring;
    options.epsilon.decay = EpsilonDecay::kConstant;
    options.epsilon.start = 1.0;
    options.learning_rate.power = 1.0;
    options.curve_points = 0;
    const ControlResult result = LearnControl(mdp, options);
    const int A = mdp.num_actions();
    for (int s = 0; s < mdp.num_states(); ++s) {
      if (mdp.is_terminal(s)) continue;
      for (int a = 0; a < A; ++a) {
        const int64_t row = mdp.row(s, a);
        const double mean = mdp.expected_reward(s, a);
        double variance = 0.0;
        for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
             ++k) {
          variance +=
              mdp.probabilities()[k] * std::pow(mdp.rewards()[k] - mean, 2);
        }
        const int64_t n = result.visits_s_a[s * A + a];
        ASSERT_GT(n, 1000);
        EXPECT_NEAR(result.q_s_a[s * A + a], mean,
                    4.5 * std::sqrt(variance / static_cast<double>(n)) + 1e-12)
            << "s " << s << " a " << a;
      }
    }
  }
}

// The fixed point of the on-policy methods at a constant epsilon: the best
// epsilon-soft policy's Q (Sutton & Barto, 5.4), by value iteration on
// Q(s, a) = r(s, a) + gamma sum_s' P(s'|s,a) (epsilon mean_a' Q(s', a') +
// (1 - epsilon) max_a' Q(s', a')), a contraction of modulus gamma: 2000
// sweeps at gamma 0.9 leave 0.9^2000 of the start. With epsilon = 0 it is
// Q*, which OptimalQValues computes by policy iteration: the test checks
// that too, so the two references share no code and agree. The mean and the
// maximum range over a state's available actions; an unavailable pair's Q is
// NaN, as the methods report it.
std::vector<double> EpsilonSoftOptimalQ(const Mdp& mdp, double gamma,
                                        double epsilon) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  std::vector<double> q(static_cast<size_t>(S) * A, 0.0), v(S, 0.0);
  for (int sweep = 0; sweep < 2000; ++sweep) {
    for (int s = 0; s < S; ++s) {
      if (mdp.is_terminal(s)) continue;
      double sum = 0.0, best = -std::numeric_limits<double>::infinity();
      int available = 0;
      for (int a = 0; a < A; ++a) {
        if (!mdp.is_available(s, a)) continue;
        ++available;
        sum += q[s * A + a];
        best = std::max(best, q[s * A + a]);
      }
      v[s] = epsilon * sum / available + (1.0 - epsilon) * best;
    }
    for (int s = 0; s < S; ++s) {
      if (mdp.is_terminal(s)) continue;
      for (int a = 0; a < A; ++a) {
        if (!mdp.is_available(s, a)) continue;
        const int64_t row = mdp.row(s, a);
        double value = mdp.expected_reward(s, a);
        for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
             ++k) {
          value += gamma * mdp.probabilities()[k] * v[mdp.next_states()[k]];
        }
        q[s * A + a] = value;
      }
    }
  }
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      if (!mdp.is_available(s, a)) {
        q[s * A + a] = std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
  return q;
}

// Over the pairs where both are numbers; a pair that is NaN in one only (an
// unavailable pair given a value, or the reverse) makes it infinite.
double MaxDifference(const std::vector<double>& a,
                     const std::vector<double>& b) {
  double largest = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) != std::isnan(b[i])) {
      return std::numeric_limits<double>::infinity();
    }
    if (!std::isnan(a[i])) largest = std::max(largest, std::abs(a[i] - b[i]));
  }
  return largest;
}

// Each method against its reference, max |Q - reference| over every pair:
// Q* for q-learning (off-policy, it learns Q* whatever the behaviour), with
// epsilon from 1 down to 0.1 linearly over the first half of the run; the
// epsilon-soft optimum for sarsa and expected sarsa at a constant epsilon of
// 0.1 (on-policy, they learn the Q of the epsilon-greedy policy they follow,
// not Q*: on the lake, where a random step beside a hole costs, its greedy
// policy even differs from the optimal one, and against Q* their error is
// 1.3). Exploring starts, alpha = 1 / n(s, a)^0.8.
//
// The budget: 1 / n^0.8 forgets its start slowly, and bootstrapping at
// gamma = 0.9 stretches that by 1 / (1 - gamma), so the lake needs about
// 10^6 steps (16000 updates a pair) to get q-learning within 0.06. The
// tolerances come from repeated seeds: over seeds 1 to 10 the largest error
// was, per case, q-learning 0.051 / sarsa 0.072 / expected sarsa 0.079
// (random 8x3, gamma 0.8, 4 x 10^5 steps) and 0.060 / 0.133 / 0.155
// (frozenlake4x4, gamma 0.9, 10^6 steps), with q-learning's greedy policy
// optimal on every seed. Each tolerance is about twice the largest error
// seen, so a seed that fails it is far outside what the method does, while
// an update that bootstraps on the wrong term (max for sarsa, which learns
// Q*, misses the lake's epsilon-soft optimum by 1.3; no
// discount diverges) fails it. One seed runs here.
struct Case {
  const char* name;
  Mdp mdp;
  double gamma;
  int64_t steps;
  double q_learning_tolerance;
  double on_policy_tolerance;
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  cases.push_back({"random 8x3", testing::RandomMdp(8, 3, 3, 1, 11), 0.8,
                   400000, 0.1, 0.15});
  cases.push_back({"frozenlake4x4", BuildFrozenLake(FrozenLake4x4Map()), 0.9,
                   1000000, 0.12, 0.3});
  // With action sets (the last action, the best, unavailable in half the
  // states): every draw, max and mean over the available actions only.
  cases.push_back({"random masked 8x3",
                   testing::RandomMaskedMdp(8, 3, 3, 1, 11), 0.8, 400000, 0.1,
                   0.15});
  return cases;
}

TEST(ControlTest, EveryMethodLearnsItsFixedPoint) {
  constexpr double kFinalEpsilon = 0.1;
  for (const Case& c : Cases()) {
    const std::vector<double> q_star = OptimalQValues(c.mdp, c.gamma);
    ASSERT_LT(MaxDifference(q_star, EpsilonSoftOptimalQ(c.mdp, c.gamma, 0.0)),
              1e-9);
    const std::vector<double> q_soft =
        EpsilonSoftOptimalQ(c.mdp, c.gamma, kFinalEpsilon);
    // rho . V*, V* = max_a Q*: what an optimal greedy policy is worth.
    double best = 0.0;
    const int A = c.mdp.num_actions();
    for (int s = 0; s < c.mdp.num_states(); ++s) {
      double v = -std::numeric_limits<double>::infinity();
      for (int a = 0; a < A; ++a) {
        if (c.mdp.is_available(s, a)) v = std::max(v, q_star[s * A + a]);
      }
      best += c.mdp.start_distribution()[s] * v;
    }
    for (const ControlMethodInfo& info : ControlMethods()) {
      const bool off_policy = info.method == ControlMethod::kQLearning;
      for (uint64_t seed : {1}) {
        SCOPED_TRACE(std::string(c.name) + " " + info.name + " seed " +
                     std::to_string(seed));
        ControlOptions options;
        options.method = info.method;
        options.gamma = c.gamma;
        options.steps = c.steps;
        options.seed = seed;
        options.start = EpisodeStart::kExploring;
        options.epsilon.decay =
            off_policy ? EpsilonDecay::kLinear : EpsilonDecay::kConstant;
        options.epsilon.start = off_policy ? 1.0 : kFinalEpsilon;
        options.epsilon.end = kFinalEpsilon;
        options.epsilon.steps = 0.5 * static_cast<double>(c.steps);
        options.curve_points = 4;
        options.reference_q_s_a = q_star;
        const ControlResult result = LearnControl(c.mdp, options);
        ASSERT_TRUE(result.summary.converged()) << result.summary.message;
        const double error =
            MaxDifference(result.q_s_a, off_policy ? q_star : q_soft);
        EXPECT_LE(error,
                  off_policy ? c.q_learning_tolerance : c.on_policy_tolerance);
        if (off_policy) {
          EXPECT_NEAR(result.greedy_value, best, 1e-9);
        }
        EXPECT_EQ(result.curve.back().step, c.steps);
        EXPECT_DOUBLE_EQ(result.curve.back().q_error,
                         MaxDifference(result.q_s_a, q_star));
        EXPECT_DOUBLE_EQ(result.curve.back().greedy_value, result.greedy_value);
        for (int s = 0; s < c.mdp.num_states(); ++s) {
          EXPECT_TRUE(c.mdp.is_available(s, result.greedy_policy[s]));
          for (int a = 0; a < A; ++a) {
            if (c.mdp.is_available(s, a)) continue;
            EXPECT_EQ(result.visits_s_a[s * A + a], 0) << s << " " << a;
          }
        }
      }
    }
  }
}

TEST(ControlTest, SameSeedSameQ) {
  const Mdp mdp = testing::RandomMdp(5, 2, 2, 1, 3);
  ControlOptions options;
  options.steps = 20000;
  options.curve_points = 0;
  const ControlResult a = LearnControl(mdp, options);
  const ControlResult b = LearnControl(mdp, options);
  EXPECT_EQ(a.q_s_a, b.q_s_a);
  options.seed = 2;
  EXPECT_NE(LearnControl(mdp, options).q_s_a, a.q_s_a);
}

TEST(ControlTest, RefusesBadOptions) {
  const Mdp mdp = testing::RandomMdp(5, 2, 2, 1, 3);
  ControlOptions options;
  options.gamma = 1.0;
  EXPECT_THROW(LearnControl(mdp, options), InvalidInput);
  options = {};
  options.epsilon.start = 1.5;
  EXPECT_THROW(LearnControl(mdp, options), InvalidInput);
  options = {};
  options.learning_rate.scale = 0.0;
  EXPECT_THROW(LearnControl(mdp, options), InvalidInput);
  options = {};
  options.reference_q_s_a = {1.0};
  EXPECT_THROW(LearnControl(mdp, options), InvalidInput);
}

}  // namespace
}  // namespace bellman
