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

}  // namespace
}  // namespace bellman
