#include "bellman/mdp/policy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "bellman/mdp/base/error.h"
#include "bellman/tests/random_mdp.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(StochasticPolicyTest, FromDeterministicPutsAllMassOnTheAction) {
  const DeterministicPolicy actions = {2, 0, 1};
  const StochasticPolicy pi = StochasticPolicy::FromDeterministic(actions, 3);
  for (int s = 0; s < 3; ++s) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(pi.probability(s, a), a == actions[s] ? 1.0 : 0.0);
    }
  }
}

TEST(StochasticPolicyTest, FromDeterministicRejectsAnActionOutOfRange) {
  EXPECT_THAT(
      [] {
        StochasticPolicy::FromDeterministic({0, 3}, 3);
      },
      ThrowsMessage<InvalidInput>(
          HasSubstr("policy: state 1 has action 3, out of range [0, 3)")));
  EXPECT_THAT([] { StochasticPolicy::FromDeterministic({-1}, 3); },
              ThrowsMessage<InvalidInput>(HasSubstr("state 0 has action -1")));
}

TEST(ValidatePolicyTest, NamesTheLengthAndTheBadAction) {
  const Mdp mdp = testing::RandomMdp(4, 2, 2, 1, 7);
  EXPECT_THAT(
      [&] {
        ValidatePolicy(mdp, {0, 1, 0});
      },
      ThrowsMessage<InvalidInput>(
          HasSubstr("policy has 3 actions for 4 states")));
  EXPECT_THAT(
      [&] {
        ValidatePolicy(mdp, {0, 1, 2, 0});
      },
      ThrowsMessage<InvalidInput>(HasSubstr("state 2 has action 2")));
}

}  // namespace
}  // namespace bellman

namespace bellman {
namespace {

// Each state's largest probability wins; equal ones go to the lowest action.
TEST(MostLikelyActions, TakesTheLargestProbabilityTiesToTheLowest) {
  StochasticPolicy policy(3, 3);  // uniform: all ties
  policy.mutable_row(1)[0] = 0.2;
  policy.mutable_row(1)[1] = 0.1;
  policy.mutable_row(1)[2] = 0.7;
  policy.mutable_row(2)[0] = 0.1;
  policy.mutable_row(2)[1] = 0.45;
  policy.mutable_row(2)[2] = 0.45;
  EXPECT_EQ(MostLikelyActions(policy), (DeterministicPolicy{0, 2, 1}));
}

// RandomMaskedMdp(6, 3, ...): state 0 lacks its last action, and so do others.
TEST(ActionSetPolicyTest, ValidatePolicyRefusesAnUnavailableAction) {
  const Mdp mdp = testing::RandomMaskedMdp(6, 3, 2, 1, 4);
  ASSERT_FALSE(mdp.is_available(0, 2));
  DeterministicPolicy policy = FirstAvailableActions(mdp);
  EXPECT_NO_THROW(ValidatePolicy(mdp, policy));
  policy[0] = 2;
  EXPECT_THAT([&] { ValidatePolicy(mdp, policy); },
              ThrowsMessage<InvalidInput>(
                  "policy: state 0 has action 2, which is not available in "
                  "that state"));
}

TEST(ActionSetPolicyTest, StochasticValidateRefusesMassOnAnUnavailableAction) {
  const Mdp mdp = testing::RandomMaskedMdp(6, 3, 2, 1, 4);
  StochasticPolicy uniform = UniformOverAvailableActions(mdp);
  EXPECT_NO_THROW(uniform.Validate(mdp));
  // The plain uniform policy gives every action 1/3, the unavailable one too.
  EXPECT_THAT(
      [&] { StochasticPolicy(6, 3).Validate(mdp); },
      ThrowsMessage<InvalidInput>(HasSubstr(
          "policy: state 0 gives probability 0.333333333333 to action 2, "
          "which is not available in that state")));
}

TEST(ActionSetPolicyTest, UniformFirstAndSetsAgreeWithTheMask) {
  const Mdp mdp = testing::RandomMaskedMdp(12, 3, 2, 1, 8);
  const StochasticPolicy uniform = UniformOverAvailableActions(mdp);
  const DeterministicPolicy first = FirstAvailableActions(mdp);
  const ActionSets sets(mdp);
  for (int s = 0; s < mdp.num_states(); ++s) {
    int count = 0;
    for (int a = 0; a < 3; ++a) count += mdp.is_available(s, a);
    std::vector<int> listed(sets.of(s).begin(), sets.of(s).end());
    EXPECT_EQ(listed, mdp.available_actions(s));
    EXPECT_EQ(first[s], listed.front());
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(uniform.probability(s, a),
                mdp.is_available(s, a) ? 1.0 / count : 0.0);
    }
  }
  // With every action available: one shared list, the plain uniform policy.
  const Mdp full = testing::RandomMdp(4, 3, 2, 1, 8);
  const ActionSets all(full);
  EXPECT_EQ(all.of(0).data(), all.of(3).data());
  EXPECT_EQ(UniformOverAvailableActions(full).probability(1, 2), 1.0 / 3);
}

}  // namespace
}  // namespace bellman
