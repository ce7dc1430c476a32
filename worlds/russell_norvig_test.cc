#include "bellman/worlds/russell_norvig.h"

#include <gtest/gtest.h>

#include <string>

#include "bellman/mdp/analysis.h"
#include "bellman/worlds/world_registry.h"

namespace bellman {
namespace {

int StateNamed(const Mdp& mdp, const std::string& name) {
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.state_name(s) == name) return s;
  }
  ADD_FAILURE() << "no state " << name;
  return 0;
}

// P(to | from, a) and the reward of that outcome, from the stored entries.
struct Outcome {
  double probability = 0.0;
  double reward = 0.0;
};
Outcome OutcomeOf(const Mdp& mdp, const std::string& from, int a,
                  const std::string& to) {
  const int64_t row = mdp.row(StateNamed(mdp, from), a);
  Outcome outcome;
  for (int32_t k = mdp.row_offsets()[row]; k < mdp.row_offsets()[row + 1];
       ++k) {
    if (mdp.next_states()[k] == StateNamed(mdp, to)) {
      outcome.probability += mdp.probabilities()[k];
      outcome.reward = mdp.rewards()[k];
    }
  }
  return outcome;
}

constexpr int kLeft = 0, kRight = 2, kUp = 3;

// AIMA Figure 17.1: 0.8 the intended way, 0.1 to each side, bumps stay put,
// -0.04 a step, +1 and -1 on entering the terminal squares.
TEST(RussellNorvigTest, MovesAsTheBookSays) {
  const Mdp mdp = BuildRussellNorvig4x3();
  ASSERT_EQ(mdp.num_states(), 12);
  // Up from the start: (1,2) ahead, (2,1) to the right, the edge to the left.
  EXPECT_DOUBLE_EQ(OutcomeOf(mdp, "(1,1)", kUp, "(1,2)").probability, 0.8);
  EXPECT_DOUBLE_EQ(OutcomeOf(mdp, "(1,1)", kUp, "(2,1)").probability, 0.1);
  EXPECT_DOUBLE_EQ(OutcomeOf(mdp, "(1,1)", kUp, "(1,1)").probability, 0.1);
  EXPECT_DOUBLE_EQ(OutcomeOf(mdp, "(1,1)", kUp, "(1,2)").reward, -0.04);
  // Right from (3,3) into +1, and from (3,2) into -1.
  EXPECT_DOUBLE_EQ(OutcomeOf(mdp, "(3,3)", kRight, "(4,3)").probability, 0.8);
  EXPECT_DOUBLE_EQ(OutcomeOf(mdp, "(3,3)", kRight, "(4,3)").reward, 0.96);
  EXPECT_DOUBLE_EQ(OutcomeOf(mdp, "(3,3)", kRight, "(3,3)").probability, 0.1);
  EXPECT_DOUBLE_EQ(OutcomeOf(mdp, "(3,2)", kRight, "(4,2)").reward, -1.04);
  // The wall at (2,2) stops a move into it.
  EXPECT_DOUBLE_EQ(OutcomeOf(mdp, "(1,2)", kRight, "(1,2)").probability, 0.8);
  EXPECT_DOUBLE_EQ(OutcomeOf(mdp, "(3,2)", kLeft, "(3,2)").probability, 0.8);
  EXPECT_EQ(OutcomeOf(mdp, "(1,2)", kRight, "(2,2)").probability, 0.0);
  for (const char* terminal : {"(4,3)", "(4,2)", "(2,2)"}) {
    EXPECT_TRUE(mdp.is_terminal(StateNamed(mdp, terminal))) << terminal;
  }
  EXPECT_EQ(mdp.num_terminal_states(), 3);
  EXPECT_EQ(mdp.start_distribution()[StateNamed(mdp, "(1,1)")], 1.0);
}

// The classic stochastic shortest path: gamma = 1 is accepted, though some
// policies never end (bumping into the wall for ever).
TEST(RussellNorvigTest, IsAStochasticShortestPath) {
  const Mdp mdp = FindWorld("aima4x3").Build();
  EXPECT_FALSE(EveryPolicyTerminates(mdp));
  EXPECT_NO_THROW(CheckDiscount(mdp, 1.0));
}

}  // namespace
}  // namespace bellman
