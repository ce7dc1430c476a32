#include "bellman/mdp/analysis.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/brute_force.h"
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
  std::vector<bool> avoidable(mdp.num_states(), false);
  testing::ForEachDeterministicPolicy(mdp, [&](const std::vector<int>& policy) {
    const std::vector<bool> reaches = testing::ReachesTermination(mdp, policy);
    for (int s = 0; s < mdp.num_states(); ++s) {
      if (!reaches[s]) avoidable[s] = true;
    }
  });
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

// The states from which a terminal state can be reached under some
// stationary deterministic policy: the union over all A^S of them of the
// states that reach one in P_pi's support graph (brute force, as above).
std::vector<bool> StatesSomePolicyLeadsToTermination(const Mdp& mdp) {
  std::vector<bool> reachable(mdp.num_states(), false);
  testing::ForEachDeterministicPolicy(mdp, [&](const std::vector<int>& policy) {
    const std::vector<bool> reaches = testing::ReachesTermination(mdp, policy);
    for (int s = 0; s < mdp.num_states(); ++s) {
      reachable[s] = reachable[s] || reaches[s];
    }
  });
  return reachable;
}

// The (s, a) pairs that belong to an end component, from the definition: a
// non-empty set E of pairs of non-terminal states whose outcomes all lie
// among E's states, which E's edges connect strongly. Every subset of the
// S x A pairs is tried (small models only).
std::vector<bool> EndComponentPairs(const Mdp& mdp) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  const int pairs = S * A;  // pair p = s * A + a
  std::vector<bool> member(pairs, false);
  for (int64_t subset = 1; subset < (int64_t{1} << pairs); ++subset) {
    std::vector<bool> in_states(S, false);
    for (int p = 0; p < pairs; ++p) {
      if (subset >> p & 1) in_states[p / A] = true;
    }
    bool closed = true;
    std::vector<std::vector<bool>> linked(S, std::vector<bool>(S, false));
    for (int p = 0; p < pairs && closed; ++p) {
      if (!(subset >> p & 1)) continue;
      const int s = p / A;
      const int64_t r = mdp.row(s, p % A);
      if (mdp.is_terminal(s)) closed = false;
      for (int32_t k = mdp.row_offsets()[r]; k < mdp.row_offsets()[r + 1];
           ++k) {
        const int t = mdp.next_states()[k];
        if (!in_states[t]) closed = false;
        linked[s][t] = true;
      }
    }
    if (!closed) continue;
    // Transitive closure (Warshall), then every pair of states linked.
    for (int m = 0; m < S; ++m) {
      for (int i = 0; i < S; ++i) {
        for (int j = 0; j < S; ++j) {
          if (linked[i][m] && linked[m][j]) linked[i][j] = true;
        }
      }
    }
    bool strongly_connected = true;
    for (int i = 0; i < S; ++i) {
      for (int j = 0; j < S; ++j) {
        if (in_states[i] && in_states[j] && i != j && !linked[i][j]) {
          strongly_connected = false;
        }
      }
    }
    if (!strongly_connected) continue;
    for (int p = 0; p < pairs; ++p) {
      if (subset >> p & 1) member[p] = true;
    }
  }
  return member;
}

// ProperPolicy finds a policy that terminates from every state exactly where
// the brute force finds every state led to a terminal state by some policy,
// and otherwise counts and names the others.
TEST(ProperPolicyTest, ExistsExactlyWhereEveryStateCanReachTermination) {
  int found = 0, refused = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const Mdp mdp =
        testing::RandomMdp(6, 2, 1 + static_cast<int>(seed % 2), 1, seed);
    const std::vector<bool> reachable = StatesSomePolicyLeadsToTermination(mdp);
    const auto missing = std::count(reachable.begin(), reachable.end(), false);
    if (missing == 0) {
      ++found;
      const DeterministicPolicy policy = ProperPolicy(mdp);
      EXPECT_TRUE(
          PolicyTerminates(mdp, [&](int s, int a) { return policy[s] == a; }))
          << "seed " << seed;
      continue;
    }
    ++refused;
    const int first =
        static_cast<int>(std::find(reachable.begin(), reachable.end(), false) -
                         reachable.begin());
    EXPECT_THAT(
        [&] { ProperPolicy(mdp); },
        ::testing::ThrowsMessage<InvalidInput>(HasSubstr(
            "gamma = 1 needs a policy that reaches a terminal state from "
            "every state, but from " +
            internal::Counted(missing, "state") +
            internal::StrFormat(" (first: s%d) no policy does", first))))
        << "seed " << seed;
  }
  EXPECT_GE(found, 20);
  EXPECT_GE(refused, 20);
}

// gamma = 1 is accepted exactly where a proper policy exists and every pair
// of an end component (the brute force above) loses reward.
TEST(CheckStochasticShortestPathTest, AgreesWithEndComponentsByBruteForce) {
  int accepted = 0, refused_for_loops = 0;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    // 4 states and 2 actions: 2^8 subsets of pairs for the oracle.
    const Mdp mdp =
        testing::RandomMdp(4, 2, 1 + static_cast<int>(seed % 2), 1, seed);
    const std::vector<bool> reachable = StatesSomePolicyLeadsToTermination(mdp);
    if (std::count(reachable.begin(), reachable.end(), false) > 0) {
      EXPECT_THROW(CheckDiscount(mdp, 1.0), InvalidInput) << "seed " << seed;
      continue;
    }
    const std::vector<bool> member = EndComponentPairs(mdp);
    int offending = -1;
    for (int p = 0; p < static_cast<int>(member.size()); ++p) {
      const int s = p / mdp.num_actions(), a = p % mdp.num_actions();
      if (member[p] && mdp.expected_reward(s, a) >= 0.0 && offending < 0) {
        offending = p;
      }
    }
    EXPECT_EQ(EveryPolicyTerminates(mdp),
              std::find(member.begin(), member.end(), true) == member.end())
        << "seed " << seed;
    if (offending < 0) {
      ++accepted;
      EXPECT_NO_THROW(CheckDiscount(mdp, 1.0)) << "seed " << seed;
      continue;
    }
    ++refused_for_loops;
    // The message names the first offending pair in state order.
    EXPECT_THAT(
        [&] { CheckDiscount(mdp, 1.0); },
        ::testing::ThrowsMessage<InvalidInput>(HasSubstr(internal::StrFormat(
            "taking action a%d in state s%d, whose reward",
            offending % mdp.num_actions(), offending / mdp.num_actions()))))
        << "seed " << seed;
  }
  EXPECT_GE(accepted, 20);
  EXPECT_GE(refused_for_loops, 20);
}

// CheckPolicyDiscount at gamma = 1 refuses exactly the policies that some
// state never leads to termination, by the brute force's reachability.
TEST(CheckPolicyDiscountTest, GammaOneNeedsThePolicyToTerminate) {
  int refused = 0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const Mdp mdp = testing::RandomMdp(5, 2, 1, 1, seed);
    const auto takes_first = [](int, int a) { return a == 0; };
    // The policy "action 0" alone is this model with action 0 only: the
    // brute force of that one-action model is its reachability.
    MdpBuilder builder(mdp.num_states(), 1);
    for (int s = 0; s < mdp.num_states(); ++s) {
      if (mdp.is_terminal(s)) {
        builder.SetTerminal(s);
        continue;
      }
      const int64_t r = mdp.row(s, 0);
      for (int32_t k = mdp.row_offsets()[r]; k < mdp.row_offsets()[r + 1];
           ++k) {
        builder.AddTransition(s, 0, mdp.next_states()[k],
                              mdp.probabilities()[k], 0.0);
      }
    }
    const std::vector<bool> reaches =
        StatesSomePolicyLeadsToTermination(std::move(builder).Build());
    const auto missing = std::count(reaches.begin(), reaches.end(), false);
    EXPECT_EQ(PolicyTerminates(mdp, takes_first), missing == 0);
    EXPECT_NO_THROW(CheckPolicyDiscount(mdp, 0.99, takes_first));
    if (missing == 0) {
      EXPECT_NO_THROW(CheckPolicyDiscount(mdp, 1.0, takes_first));
      continue;
    }
    ++refused;
    EXPECT_THAT(
        [&] { CheckPolicyDiscount(mdp, 1.0, takes_first); },
        ::testing::ThrowsMessage<InvalidInput>(HasSubstr(
            "gamma = 1 needs the policy to reach a terminal state from every "
            "state, but from " +
            internal::Counted(missing, "state"))))
        << "seed " << seed;
  }
  EXPECT_GE(refused, 10);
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
    // A policy can stay in "first" for ever, and its staying pays 0.
    EXPECT_THAT(e.what(), HasSubstr("gamma = 1"));
    EXPECT_THAT(e.what(),
                HasSubstr("stay for ever among 1 state taking action a1 in "
                          "state first, whose reward 0 is not negative"));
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
