#include "bellman/algorithms/planning/sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"

namespace bellman {
namespace {

// The corridor 0 -> 1 -> ... -> n-1 pays 1 on entering its terminal end, so
// every quantity of its one episode has a closed form.
TEST(SampleEpisode, CorridorEpisodeHasItsClosedForm) {
  constexpr int kStates = 6;
  const Mdp corridor = testing::Corridor(kStates);
  const StochasticPolicy only_action(kStates, 1);
  Rng rng(1);
  const Episode episode = SampleEpisode(corridor, only_action, 100, rng);
  ASSERT_EQ(episode.length(), kStates - 1);
  EXPECT_TRUE(episode.terminated);
  for (int t = 0; t < episode.length(); ++t) {
    EXPECT_EQ(episode.states[t], t);
    EXPECT_EQ(episode.actions[t], 0);
    EXPECT_EQ(episode.rewards[t], t == kStates - 2 ? 1.0 : 0.0);
  }
  EXPECT_EQ(TotalReturn(episode), 1.0);
  const double gamma = 0.9;
  EXPECT_DOUBLE_EQ(DiscountedReturn(episode, gamma),
                   std::pow(gamma, kStates - 2));
  std::vector<double> to_go;
  RewardToGo(episode, gamma, &to_go);
  ASSERT_EQ(to_go.size(), episode.rewards.size());
  for (int t = 0; t < episode.length(); ++t) {
    EXPECT_DOUBLE_EQ(to_go[t], std::pow(gamma, kStates - 2 - t)) << t;
  }
}

// Reusing one Episode gives the episodes fresh ones would, draw for draw: no
// step of a longer earlier episode survives into a shorter later one.
TEST(SampleEpisode, IntoReusesStorageAndDrawsTheSame) {
  const Mdp mdp = testing::RandomMdp(12, 3, 3, 2, 7);
  const StochasticPolicy uniform(12, 3);
  Rng fresh(4);
  Rng reused(4);
  Episode episode;
  for (int k = 0; k < 50; ++k) {
    const Episode expected = SampleEpisode(mdp, uniform, 30, fresh);
    SampleEpisodeInto(mdp, uniform, 30, reused, &episode);
    EXPECT_EQ(episode.states, expected.states) << k;
    EXPECT_EQ(episode.actions, expected.actions) << k;
    EXPECT_EQ(episode.rewards, expected.rewards) << k;
    EXPECT_EQ(episode.terminated, expected.terminated) << k;
  }
}

TEST(SampleEpisode, HorizonCutsTheEpisodeShort) {
  const Mdp corridor = testing::Corridor(6);
  const DeterministicPolicy only_action(6, 0);
  Rng rng(1);
  const Episode episode = SampleEpisode(corridor, only_action, 3, rng);
  EXPECT_EQ(episode.length(), 3);
  EXPECT_FALSE(episode.terminated);
  EXPECT_EQ(TotalReturn(episode), 0.0);
}

TEST(SampleEpisode, TerminalStartGivesAnEmptyTerminatedEpisode) {
  const Mdp corridor = testing::Corridor(4);
  Rng rng(1);
  const Episode episode =
      SampleEpisodeFrom(corridor, StochasticPolicy(4, 1), 3, 10, rng);
  EXPECT_EQ(episode.length(), 0);
  EXPECT_TRUE(episode.terminated);
}

// Reward-to-go with gamma = 1 is the suffix sum of the rewards, and G_0 is the
// return, on episodes of a random MDP.
TEST(RewardToGo, IsTheSuffixSumOfTheRewards) {
  const Mdp mdp = testing::RandomMdp(12, 3, 3, 2, 7);
  const StochasticPolicy uniform(12, 3);
  Rng rng(3);
  std::vector<double> to_go;
  for (int k = 0; k < 20; ++k) {
    const Episode episode = SampleEpisode(mdp, uniform, 30, rng);
    RewardToGo(episode, 1.0, &to_go);
    for (int t = 0; t < episode.length(); ++t) {
      const double suffix = std::accumulate(episode.rewards.begin() + t,
                                            episode.rewards.end(), 0.0);
      EXPECT_NEAR(to_go[t], suffix, 1e-12);
    }
    if (episode.length() > 0) {
      EXPECT_NEAR(to_go[0], TotalReturn(episode), 1e-12);
    }
  }
}

// The mean discounted return from rho estimates sum_s rho(s) V^pi(s), computed
// exactly by a sparse solve. The horizon leaves gamma^H <= 1e-9 of the value
// out; the check allows 4 standard errors (a false failure about 6 times in
// 100000 for a normal mean).
TEST(SampleEpisode, MeanDiscountedReturnEstimatesTheStartValue) {
  constexpr int kStates = 10;
  const Mdp mdp = testing::RandomMdp(kStates, 2, 3, 1, 11);
  StochasticPolicy policy(kStates, 2);
  for (int s = 0; s < kStates; ++s) {
    policy.mutable_row(s)[0] = 0.7;
    policy.mutable_row(s)[1] = 0.3;
  }
  const double gamma = 0.8;
  const std::vector<double> v = EvaluatePolicyExact(mdp, policy, gamma).values;
  double start_value = 0.0;
  for (int s = 0; s < kStates; ++s) {
    start_value += mdp.start_distribution()[s] * v[s];
  }
  constexpr int kEpisodes = 20000;
  const int horizon =
      static_cast<int>(std::ceil(std::log(1e-9) / std::log(gamma)));
  Rng rng(5);
  double sum = 0.0;
  double sum_of_squares = 0.0;
  for (int k = 0; k < kEpisodes; ++k) {
    const double g =
        DiscountedReturn(SampleEpisode(mdp, policy, horizon, rng), gamma);
    sum += g;
    sum_of_squares += g * g;
  }
  const double mean = sum / kEpisodes;
  const double variance = sum_of_squares / kEpisodes - mean * mean;
  const double standard_error = std::sqrt(variance / kEpisodes);
  EXPECT_NEAR(mean, start_value, 4.0 * standard_error + 1e-9);
}

TEST(ReplayBuffer, KeepsTheLastCapacityTransitions) {
  ReplayBuffer buffer(4);
  for (int n = 0; n < 10; ++n) {
    buffer.Add(Transition{n, 0, 0.0, n + 1, false});
  }
  ASSERT_EQ(buffer.size(), 4u);
  std::vector<int> kept;
  for (size_t i = 0; i < buffer.size(); ++i) kept.push_back(buffer[i].state);
  std::sort(kept.begin(), kept.end());
  EXPECT_EQ(kept, (std::vector<int>{6, 7, 8, 9}));
}

// Each of 8 slots is drawn with probability 1/8: over 80000 draws each count is
// 10000 with standard deviation 93.5; 5 deviations bound them all with a false
// failure below 5e-6.
TEST(ReplayBuffer, SamplesUniformly) {
  constexpr int kSlots = 8;
  constexpr int kDraws = 80000;
  ReplayBuffer buffer(kSlots);
  for (int n = 0; n < kSlots; ++n) buffer.Add(Transition{n, 0, 0.0, 0, false});
  std::vector<int> counts(kSlots, 0);
  Rng rng(9);
  for (int k = 0; k < kDraws; ++k) ++counts[buffer.Sample(rng).state];
  const double expected = static_cast<double>(kDraws) / kSlots;
  const double deviation =
      std::sqrt(kDraws * (1.0 / kSlots) * (1 - 1.0 / kSlots));
  for (const int count : counts) EXPECT_NEAR(count, expected, 5 * deviation);
}

// Collected transitions are real ones: done exactly when s' is terminal, and
// each episode restarts from rho after termination or the horizon.
TEST(CollectTransitions, RestartsAfterTerminationAndHorizon) {
  const Mdp corridor = testing::Corridor(4);  // 0 -> 1 -> 2 -> 3 (terminal)
  ReplayBuffer buffer(100);
  Rng rng(1);
  CollectTransitions(corridor, StochasticPolicy(4, 1), 7, 100, rng, &buffer);
  ASSERT_EQ(buffer.size(), 7u);
  const int expected_states[] = {0, 1, 2, 0, 1, 2, 0};
  for (size_t i = 0; i < buffer.size(); ++i) {
    EXPECT_EQ(buffer[i].state, expected_states[i]);
    EXPECT_EQ(buffer[i].next_state, expected_states[i] + 1);
    EXPECT_EQ(buffer[i].done, corridor.is_terminal(buffer[i].next_state));
    EXPECT_EQ(buffer[i].reward, buffer[i].done ? 1.0 : 0.0);
  }
  ReplayBuffer short_episodes(100);
  CollectTransitions(corridor, StochasticPolicy(4, 1), 4, 2, rng,
                     &short_episodes);
  for (size_t i = 0; i < short_episodes.size(); ++i) {
    EXPECT_EQ(short_episodes[i].state, static_cast<int>(i % 2));
  }
}

TEST(Sampling, BadArgumentsAreRefused) {
  const Mdp corridor = testing::Corridor(4);
  Rng rng(1);
  EXPECT_THROW(SampleEpisode(corridor, StochasticPolicy(4, 1), 0, rng),
               InvalidInput);
  EXPECT_THROW(SampleEpisode(corridor, StochasticPolicy(3, 1), 5, rng),
               InvalidInput);
  EXPECT_THROW(SampleEpisode(corridor, DeterministicPolicy(2, 0), 5, rng),
               InvalidInput);
  EXPECT_THROW(SampleEpisodeFrom(corridor, StochasticPolicy(4, 1), 9, 5, rng),
               InvalidInput);
  EXPECT_THROW(ReplayBuffer(0), InvalidInput);
  ReplayBuffer buffer(10);
  EXPECT_THROW(
      CollectTransitions(corridor, StochasticPolicy(4, 1), 0, 5, rng, &buffer),
      InvalidInput);
  MdpBuilder builder(2, 1);
  builder.AddTransition(0, 0, 1, 1.0, 0.0);
  builder.SetTerminal(1);
  builder.SetStartState(1);
  const Mdp starts_terminal = std::move(builder).Build();
  EXPECT_THROW(CollectTransitions(starts_terminal, StochasticPolicy(2, 1), 5, 5,
                                  rng, &buffer),
               InvalidInput);
}

}  // namespace
}  // namespace bellman
