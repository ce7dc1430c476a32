#include "bellman/algorithms/planning/greedy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"

namespace bellman {
namespace {

using ::testing::ElementsAre;

// Three states (2 terminal), four actions, built so that every Q-value is an
// exact binary fraction and ties are exact:
//
//   state 0: a0 -> 2 paying 0.5;   a1 -> 1 paying 0;    (Q = 0.5, 0 + g V(1))
//            a2 -> 2 paying 0.25;  a3 -> {1: 1/2, 2: 1/2} paying 0.5 on both.
//   state 1: a0 -> 2 paying 1;     a1..a3 -> 2 paying
//   `state1_reward_of_others`.
// With gamma = 0.5 and V = (0, 1, 0): Q(0,.) = (0.5, 0.5, 0.25, 0.5 + 0.25 =
// 0.75).
Mdp TieMdp(double state1_reward_of_others = 1.0) {
  MdpBuilder builder(3, 4);
  builder.AddTransition(0, 0, 2, 1.0, 0.5);
  builder.AddTransition(0, 1, 1, 1.0, 0.0);
  builder.AddTransition(0, 2, 2, 1.0, 0.25);
  builder.AddTransition(0, 3, 1, 0.5, 0.5);
  builder.AddTransition(0, 3, 2, 0.5, 0.5);
  builder.AddTransition(1, 0, 2, 1.0, 1.0);
  for (int a = 1; a < 4; ++a)
    builder.AddTransition(1, a, 2, 1.0, state1_reward_of_others);
  builder.SetTerminal(2);
  return std::move(builder).Build();
}

TEST(GreedyTest, ActionValuesFollowTheDefinition) {
  const Mdp mdp = TieMdp();
  const std::vector<double> v = {0.0, 1.0, 0.0};
  // Q(s,a) = r(s,a) + gamma sum P(s'|s,a) V(s'), by hand (see TieMdp).
  EXPECT_THAT(ActionValues(mdp, v, 0.5, 0), ElementsAre(0.5, 0.5, 0.25, 0.75));
  EXPECT_THAT(ActionValues(mdp, v, 0.5, 1), ElementsAre(1.0, 1.0, 1.0, 1.0));
  // A terminal state's rows are empty: Q = 0 whatever V says.
  EXPECT_THAT(ActionValues(mdp, std::vector<double>{0.0, 1.0, 5.0}, 0.5, 2),
              ElementsAre(0.0, 0.0, 0.0, 0.0));
}

TEST(GreedyTest, ExactTiesGoToTheLowestActionIndex) {
  const Mdp mdp = TieMdp();
  // gamma = 1 and V = (0, 0.5, 0): Q(0,.) = (0.5, 0.5, 0.25, 0.5 + 0.25 =
  // 0.75), so action 3 wins in state 0; in state 1 all four tie at 1 -> action
  // 0.
  EXPECT_THAT(
      PolicyFromValueFunction(mdp, std::vector<double>{0.0, 0.5, 0.0}, 1.0),
      ElementsAre(3, 0, 0));
  // gamma = 0: Q(0,.) = (0.5, 0, 0.25, 0.5): actions 0 and 3 tie exactly -> 0.
  EXPECT_THAT(
      PolicyFromValueFunction(mdp, std::vector<double>{0.0, 1.0, 0.0}, 0.0),
      ElementsAre(0, 0, 0));
  // gamma = 1, V = (0, 0.5, 0) but with state 1's other actions worth 2: -> 1.
  EXPECT_THAT(PolicyFromValueFunction(TieMdp(2.0),
                                      std::vector<double>{0.0, 0.5, 0.0}, 1.0),
              ElementsAre(3, 1, 0));
}

TEST(GreedyTest, DifferencesWithinTheTieToleranceCountAsTies) {
  // State 1: action 0 pays 1, the others 1 + delta.
  const std::vector<double> v = {0.0, 0.0, 0.0};
  for (const auto& [delta, expected_action] :
       std::vector<std::pair<double, int>>{
           {0.5e-10, 0}, {2e-10, 1}, {-2e-10, 0}}) {
    const Mdp mdp = TieMdp(1.0 + delta);
    EXPECT_EQ(PolicyFromValueFunction(mdp, v, 0.9)[1], expected_action)
        << "delta " << delta;
    // With tie tolerance 0 any positive delta wins.
    EXPECT_EQ(PolicyFromValueFunction(mdp, v, 0.9, 0.0)[1], delta > 0 ? 1 : 0)
        << "delta " << delta;
  }
}

TEST(GreedyTest, GreedyActionsListsTheTiedSet) {
  const Mdp mdp = TieMdp();
  // gamma = 0: Q(0,.) = (0.5, 0, 0.25, 0.5).
  EXPECT_THAT(GreedyActions(mdp, std::vector<double>{0.0, 1.0, 0.0}, 0.0, 0),
              ElementsAre(0, 3));
  // A tolerance of 0.3 also admits 0.25 (within 0.25 of 0.5) but not 0.
  EXPECT_THAT(
      GreedyActions(mdp, std::vector<double>{0.0, 1.0, 0.0}, 0.0, 0, 0.3),
      ElementsAre(0, 2, 3));
  EXPECT_THAT(GreedyActions(mdp, std::vector<double>{0.0, 1.0, 0.0}, 0.5, 1),
              ElementsAre(0, 1, 2, 3));
  // Near-ties inside the default tolerance are listed; outside, not.
  EXPECT_THAT(
      GreedyActions(TieMdp(1.0 - 0.5e-10), std::vector<double>(3, 0.0), 0.9, 1),
      ElementsAre(0, 1, 2, 3));
  EXPECT_THAT(
      GreedyActions(TieMdp(1.0 - 2e-10), std::vector<double>(3, 0.0), 0.9, 1),
      ElementsAre(0));
}

TEST(GreedyTest, BellmanOptimalityResidualFollowsTheDefinition) {
  const Mdp mdp = TieMdp();
  // gamma = 0.5, V = (1, 1, 0): max Q(0,.) = max(0.5, 0.5, 0.25, 0.75) = 0.75,
  // |0.75 - 1| = 0.25; max Q(1,.) = 1, |1 - 1| = 0; terminal 0 - 0 = 0.
  const std::vector<double> v = {1.0, 1.0, 0.0};
  EXPECT_EQ(BellmanOptimalityResidual(mdp, v, 0.5), 0.25);
  const GreedyPolicyAndResidual both = GreedyPolicyWithResidual(mdp, v, 0.5);
  EXPECT_EQ(both.residual, 0.25);
  EXPECT_EQ(both.policy, PolicyFromValueFunction(mdp, v, 0.5));
}

TEST(GreedyTest, GreedyPolicyWithResidualAgreesWithTheSeparateFunctions) {
  const Mdp mdp = testing::RandomMdp(40, 5, 6, 3, 21);
  std::vector<double> v(40);
  for (int s = 0; s < 40; ++s) v[s] = mdp.is_terminal(s) ? 0.0 : std::sin(s);
  const GreedyPolicyAndResidual both = GreedyPolicyWithResidual(mdp, v, 0.9);
  EXPECT_EQ(both.policy, PolicyFromValueFunction(mdp, v, 0.9));
  EXPECT_EQ(both.residual, BellmanOptimalityResidual(mdp, v, 0.9));
  // Each chosen action is among the greedy actions of its state.
  for (int s = 0; s < 40; ++s) {
    EXPECT_THAT(GreedyActions(mdp, v, 0.9, s),
                ::testing::Contains(both.policy[s]));
  }
}

// Four non-terminal states and a terminal one (4), two actions.
//   state 0: both actions pay 1       (tied)
//   state 1: a0 pays 1, a1 pays 0     (a0 strictly best)
//   state 2: a0 pays 0, a1 pays 1     (a1 strictly best)
//   state 3: a0 pays 1, a1 pays 1     (tied)
// All go to the terminal state, so with V = 0 the Q-values are the rewards.
TEST(ComparePoliciesTest, CountsExactAndWithinTiesAgreement) {
  MdpBuilder builder(5, 2);
  const double reward[4][2] = {{1, 1}, {1, 0}, {0, 1}, {1, 1}};
  for (int s = 0; s < 4; ++s) {
    for (int a = 0; a < 2; ++a)
      builder.AddTransition(s, a, 4, 1.0, reward[s][a]);
  }
  builder.SetTerminal(4);
  const Mdp mdp = std::move(builder).Build();
  const std::vector<double> v(5, 0.0);
  const DeterministicPolicy reference = {0, 0, 1, 1, 0};
  // state 0: differs, but tied            -> within ties only
  // state 1: same                         -> exact
  // state 2: differs, a0 is worse         -> disagreeing
  // state 3: same                         -> exact
  // state 4: terminal, differs            -> not counted
  const DeterministicPolicy policy = {1, 0, 0, 1, 1};
  const PolicyAgreement agreement =
      ComparePolicies(mdp, policy, reference, v, 0.9, kDefaultTieTolerance);
  EXPECT_DOUBLE_EQ(agreement.exact, 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(agreement.within_ties, 3.0 / 4.0);
  EXPECT_THAT(agreement.disagreeing_states, ElementsAre(2));
  // Identical policies agree everywhere.
  const PolicyAgreement self =
      ComparePolicies(mdp, reference, reference, v, 0.9, kDefaultTieTolerance);
  EXPECT_EQ(self.exact, 1.0);
  EXPECT_EQ(self.within_ties, 1.0);
  EXPECT_TRUE(self.disagreeing_states.empty());
}

// With every state terminal there is nothing to disagree on: the agreement is
// complete (not 0 of 0).
TEST(ComparePoliciesTest, AgreesEverywhereWhenEveryStateIsTerminal) {
  MdpBuilder builder(2, 2);
  builder.SetTerminal(0);
  builder.SetTerminal(1);
  const Mdp mdp = std::move(builder).Build();
  const PolicyAgreement agreement =
      ComparePolicies(mdp, {0, 1}, {1, 0}, std::vector<double>(2, 0.0), 0.9,
                      kDefaultTieTolerance);
  EXPECT_EQ(agreement.exact, 1.0);
  EXPECT_EQ(agreement.within_ties, 1.0);
  EXPECT_TRUE(agreement.disagreeing_states.empty());
}

}  // namespace
}  // namespace bellman
