#include "bellman/mdp/analysis.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/random_mdp.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// FrozenLake cases (course lake, holes terminal) are in
// worlds/frozen_lake_test.cc, and gamma = 1 planning on the corridor in
// algorithms/planning/planning_test.cc: this executable links neither the
// worlds nor the algorithms.

// The oracle, from the definition. A stationary deterministic policy pi
// terminates with probability 1 from every state iff every state can reach a
// terminal state in the support graph of P_pi (a finite chain is absorbed a.s.
// iff absorption is reachable from everywhere). And "every policy terminates"
// holds iff it holds for every stationary deterministic policy: if some policy
// avoids termination, the set X of EveryPolicyTerminates is non-empty and
// choosing its staying actions is a stationary deterministic policy that never
// terminates (Bertsekas & Tsitsiklis, proper policies). The set of states from
// which some policy never terminates is then the union, over stationary
// deterministic policies, of the states that cannot reach a terminal state.
// Brute force over all A^S policies.
std::vector<bool> StatesWhereSomePolicyNeverTerminates(const Mdp& mdp) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  int64_t num_policies = 1;
  for (int s = 0; s < S; ++s) num_policies *= A;
  std::vector<bool> avoidable(S, false);
  std::vector<int> policy(S);
  for (int64_t index = 0; index < num_policies; ++index) {
    int64_t code = index;
    for (int s = 0; s < S; ++s) {
      policy[s] = static_cast<int>(code % A);
      code /= A;
    }
    // Backward reachability from the terminal states, to a fixed point.
    std::vector<bool> reaches(S, false);
    for (int s = 0; s < S; ++s) reaches[s] = mdp.is_terminal(s);
    for (bool changed = true; changed;) {
      changed = false;
      for (int s = 0; s < S; ++s) {
        if (reaches[s]) continue;
        const int64_t r = mdp.row(s, policy[s]);
        for (int32_t k = mdp.row_offsets()[r]; k < mdp.row_offsets()[r + 1];
             ++k) {
          if (reaches[mdp.next_states()[k]]) {
            reaches[s] = true;
            changed = true;
            break;
          }
        }
      }
    }
    for (int s = 0; s < S; ++s) {
      if (!reaches[s]) avoidable[s] = true;
    }
  }
  return avoidable;
}

TEST(EveryPolicyTerminatesTest, TrueOnCorridors) {
  // One action: the only policy walks to the terminal end in n - 1 steps.
  // Removing states from X takes n - 1 passes here, one state per pass from the
  // end.
  for (int n : {2, 3, 10, 100}) {
    EXPECT_TRUE(EveryPolicyTerminates(testing::Corridor(n))) << "n = " << n;
  }
}

TEST(EveryPolicyTerminatesTest,
     AgreesWithBruteForceOverAllPoliciesOnRandomMdps) {
  int terminating = 0, not_terminating = 0;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    const int branching = 1 + static_cast<int>(seed % 3);
    const int num_terminal = 1 + static_cast<int>(seed % 2);
    const Mdp mdp = testing::RandomMdp(6, 2, branching, num_terminal, seed);
    const std::vector<bool> avoidable =
        StatesWhereSomePolicyNeverTerminates(mdp);
    bool expected = true;
    for (bool a : avoidable) expected = expected && !a;
    ASSERT_EQ(EveryPolicyTerminates(mdp), expected) << "seed " << seed;
    (expected ? terminating : not_terminating)++;
  }
  // The sample must exercise both answers, or it proves little.
  EXPECT_GE(terminating, 20);
  EXPECT_GE(not_terminating, 20);
}

// The gamma = 1 message counts the states from which some policy never
// terminates and names the first; the oracle is the brute force above.
TEST(CheckDiscountTest, GammaOneMessageCountsTheNonTerminatingStates) {
  int checked = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    const Mdp mdp =
        testing::RandomMdp(6, 2, 1 + static_cast<int>(seed % 3), 1, seed);
    const std::vector<bool> avoidable =
        StatesWhereSomePolicyNeverTerminates(mdp);
    int count = 0, first = -1;
    for (int s = 0; s < mdp.num_states(); ++s) {
      if (!avoidable[s]) continue;
      if (first < 0) first = s;
      ++count;
    }
    if (count == 0) {
      EXPECT_NO_THROW(CheckDiscount(mdp, 1.0)) << "seed " << seed;
      continue;
    }
    ++checked;
    try {
      CheckDiscount(mdp, 1.0);
      ADD_FAILURE() << "seed " << seed << ": expected InvalidInput";
    } catch (const InvalidInput& e) {
      EXPECT_THAT(e.what(), HasSubstr("gamma = 1"));
      EXPECT_THAT(e.what(),
                  HasSubstr("from " + internal::Counted(count, "state") +
                            internal::StrFormat(" (first: s%d)", first)))
          << "seed " << seed;
    }
  }
  EXPECT_GE(checked, 20);
}

// Two states and a terminal one (2). `state_actions` lists, per state, the
// actions' outcomes as (next, p) pairs.
Mdp SmallMdp(
    const std::vector<std::vector<std::vector<std::pair<int, double>>>>&
        state_actions) {
  const int S = static_cast<int>(state_actions.size()) + 1;
  const int A = static_cast<int>(state_actions[0].size());
  MdpBuilder builder(S, A);
  for (int s = 0; s + 1 < S; ++s) {
    for (int a = 0; a < A; ++a) {
      for (const auto& [next, p] : state_actions[s][a]) {
        builder.AddTransition(s, a, next, p, 0.0);
      }
    }
  }
  builder.SetTerminal(S - 1);
  builder.SetStateNames({"first", "second", "end"});
  return std::move(builder).Build();
}

TEST(EveryPolicyTerminatesTest, AnActionThatLoopsForeverMakesItFalse) {
  // State 0: action 0 ends, action 1 stays put: the policy "always 1" never
  // ends.
  const Mdp mdp =
      SmallMdp({{{{2, 1.0}}, {{0, 1.0}}}, {{{2, 1.0}}, {{2, 1.0}}}});
  EXPECT_FALSE(EveryPolicyTerminates(mdp));
}

TEST(EveryPolicyTerminatesTest, ALeakySelfLoopStillTerminates) {
  // Every action of state 0 stays w.p. 0.9 and ends w.p. 0.1: termination after
  // a geometric number of steps, with probability 1.
  const Mdp mdp =
      SmallMdp({{{{0, 0.9}, {2, 0.1}}, {{0, 0.9}, {1, 0.05}, {2, 0.05}}},
                {{{2, 1.0}}, {{0, 0.5}, {2, 0.5}}}});
  EXPECT_TRUE(EveryPolicyTerminates(mdp));
}

TEST(EveryPolicyTerminatesTest, ACycleBetweenTwoStatesMakesItFalse) {
  // 0 -> 1 -> 0 under action 0; action 1 ends. No action of either state stays
  // put, but together they avoid the end forever.
  const Mdp mdp =
      SmallMdp({{{{1, 1.0}}, {{2, 1.0}}}, {{{0, 1.0}}, {{2, 1.0}}}});
  EXPECT_FALSE(EveryPolicyTerminates(mdp));
}

TEST(EveryPolicyTerminatesTest, FalseWithoutTerminalStates) {
  EXPECT_FALSE(EveryPolicyTerminates(testing::RandomMdp(5, 2, 2, 0, 1)));
}

// ---------------------------------------------------------------------------------
// CheckDiscount.

TEST(CheckDiscountTest, RejectsGammaOutsideTheUnitInterval) {
  const Mdp mdp = testing::Corridor(4);
  for (double gamma : {-0.1, -1e-300, 1.0 + 1e-12, 1.5,
                       std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity()}) {
    try {
      CheckDiscount(mdp, gamma);
      ADD_FAILURE() << "gamma " << gamma << " accepted";
    } catch (const InvalidInput& e) {
      EXPECT_THAT(e.what(), HasSubstr("gamma must be in [0, 1]"));
      EXPECT_THAT(e.what(), HasSubstr(internal::FormatNumber(gamma)));
    }
  }
}

TEST(CheckDiscountTest, AcceptsGammaBelowOneEvenWhereTerminationCanBeAvoided) {
  const Mdp loops =
      SmallMdp({{{{2, 1.0}}, {{0, 1.0}}}, {{{2, 1.0}}, {{2, 1.0}}}});
  for (double gamma : {0.0, 0.5, 0.9, 0.999999}) {
    EXPECT_NO_THROW(CheckDiscount(loops, gamma)) << "gamma " << gamma;
  }
}

TEST(CheckDiscountTest,
     GammaOneAcceptedOnTheCorridorAndNamesTheStateOtherwise) {
  EXPECT_NO_THROW(CheckDiscount(testing::Corridor(10), 1.0));
  const Mdp loops =
      SmallMdp({{{{2, 1.0}}, {{0, 1.0}}}, {{{2, 1.0}}, {{2, 1.0}}}});
  try {
    CheckDiscount(loops, 1.0);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("gamma = 1"));
    EXPECT_THAT(e.what(), HasSubstr("from 1 state (first: first)"));
  }
}

// Reachability by hand: 0 -a0-> 1 -a0-> 2 (terminal); 0 -a1-> 0; 3 and 4 lead
// only to each other, and 4 reaches 2 with probability 0.5 under a1, so from 3
// everything but 0 and 1 is reachable, and from 0 only 0, 1 and 2.
TEST(ReachableFromStartTest, FollowsEveryActionFromTheStartSupport) {
  const auto build = [](std::vector<double> start) {
    MdpBuilder builder(5, 2);
    builder.AddTransition(0, 0, 1, 1.0, 0.0);
    builder.AddTransition(0, 1, 0, 1.0, 0.0);
    builder.AddTransition(1, 0, 2, 1.0, 0.0);
    builder.AddTransition(1, 1, 1, 1.0, 0.0);
    builder.AddTransition(3, 0, 4, 1.0, 0.0);
    builder.AddTransition(3, 1, 3, 1.0, 0.0);
    builder.AddTransition(4, 0, 3, 1.0, 0.0);
    builder.AddTransition(4, 1, 2, 0.5, 0.0);
    builder.AddTransition(4, 1, 4, 0.5, 0.0);
    builder.SetTerminal(2);
    builder.SetStartDistribution(std::move(start));
    return std::move(builder).Build();
  };
  EXPECT_EQ(ReachableFromStart(build({1, 0, 0, 0, 0})),
            (std::vector<uint8_t>{1, 1, 1, 0, 0}));
  EXPECT_EQ(ReachableFromStart(build({0, 0, 0, 1, 0})),
            (std::vector<uint8_t>{0, 0, 1, 1, 1}));
  // A start state with no mass is not a starting point.
  EXPECT_EQ(ReachableFromStart(build({0, 0, 0.5, 0, 0.5})),
            (std::vector<uint8_t>{0, 0, 1, 1, 1}));
}

// ---------------------------------------------------------------------------------
// CheckValueRange: the oracle is its definition, max |r| sum_{t<H} gamma^t <=
// kLargestValue / headroom, at values where both sides are exact in binary.

TEST(CheckValueRangeTest, CheckDiscountRefusesRewardsWhoseValuesOverflow) {
  const Mdp mdp = testing::PayingCorridor(3, 1.7e308);
  try {
    CheckDiscount(mdp, 0.99);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("the reward 1.7e+308 (state s0, action a0, "
                                    "next state s1) at gamma 0.99"));
    EXPECT_THAT(e.what(), HasSubstr("|r| / (1 - gamma) = 1.7e+310"));
    EXPECT_THAT(e.what(), HasSubstr("scale the rewards down or lower gamma"));
  }
}

TEST(CheckValueRangeTest, TheLimitIsSharp) {
  // At gamma = 0.5 the values reach 2 |r|: |r| = kLargestValue / 2 exactly
  // fits, the next double above does not, of either sign.
  const double fits = kLargestValue / 2.0;
  const double above = std::nextafter(fits, kLargestValue);
  EXPECT_NO_THROW(CheckValueRange(testing::PayingCorridor(3, fits), 0.5));
  EXPECT_NO_THROW(CheckValueRange(testing::PayingCorridor(3, -fits), 0.5));
  EXPECT_THROW(CheckValueRange(testing::PayingCorridor(3, above), 0.5),
               InvalidInput);
  EXPECT_THROW(CheckValueRange(testing::PayingCorridor(3, -above), 0.5),
               InvalidInput);
}

TEST(CheckValueRangeTest, GammaJustBelowOneMultipliesByAbout1e16) {
  const double gamma = 1.0 - 1e-16;  // rounds to 1 - 2^-53
  ASSERT_LT(gamma, 1.0);
  EXPECT_NO_THROW(CheckDiscount(testing::PayingCorridor(3, 1e290), gamma));
  EXPECT_THROW(CheckDiscount(testing::PayingCorridor(3, 1e300), gamma),
               InvalidInput);
}

TEST(CheckValueRangeTest, GammaOneIsBoundedOnlyByAHorizon) {
  const Mdp mdp = testing::PayingCorridor(3, 1e308);
  EXPECT_NO_THROW(CheckValueRange(mdp, 1.0));
  try {
    CheckValueRange(mdp, 1.0, 2);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("sum_{t<H} gamma^t with H = 2"));
    EXPECT_THAT(e.what(), HasSubstr("shorten the horizon"));
  }
}

TEST(CheckValueRangeTest, HeadroomDividesTheLimit) {
  // 64 steps of kLargestValue / 256 add up to a quarter of the limit.
  const Mdp mdp = testing::PayingCorridor(3, kLargestValue / 256.0);
  EXPECT_NO_THROW(CheckValueRange(mdp, 1.0, 64, 4.0));
  EXPECT_THROW(CheckValueRange(mdp, 1.0, 64, 8.0), InvalidInput);
}

}  // namespace
}  // namespace bellman
