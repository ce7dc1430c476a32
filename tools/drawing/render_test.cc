#include "bellman/tools/drawing/render.h"

#include <gtest/gtest.h>

#include "bellman/tests/compass_world.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

// A world of its own draws its own symbols and arrows: on the 3x4 grid
//   . . W *   /   ~ . B X   /   . . ~ .
// action s mod 9 in state s (north clockwise to north-west, then staying
// put), written out here by hand; the exit is terminal.
TEST(RenderPolicyGrid, DrawsAWorldsOwnSymbolsAndArrows) {
  const Mdp mdp = testing::CompassWorld();
  DeterministicPolicy policy(12);
  for (int s = 0; s < 12; ++s) policy[s] = s % testing::kCompassActions;
  EXPECT_EQ(RenderPolicyGrid(mdp, policy, false),
            " ↑   ↗  W→  *↘\n"
            "~↓   ↙  B←  X \n"
            " ·   ↑  ~↗   →\n");
  EXPECT_EQ(RenderPolicyGrid(mdp, policy, true),
            " ^   /  W>  *\\\n"
            "~v   ,  B<  X \n"
            " .   ^  ~/   >\n");
  EXPECT_EQ(PolicyGridKey(*mdp.grid()),
            "W wall, * coin, B beacon, X exit, ~ swamp");
}

// The lake's as the commands have always printed it: frozen cells blank
// before their arrow, the goal's letter alone.
TEST(RenderPolicyGrid, DrawsTheLake) {
  const Mdp mdp = BuildFrozenLake(LakeMap::Parse("SFHG\n", "row.txt"));
  const DeterministicPolicy policy = {kRight, kDown, kUp, kLeft};
  EXPECT_EQ(RenderPolicyGrid(mdp, policy, false), "S→   ↓  H↑  G \n");
  EXPECT_EQ(RenderPolicyGrid(mdp, policy, true), "S>   v  H^  G \n");
  EXPECT_EQ(PolicyGridKey(*mdp.grid()), "S start, H hole, G goal");
}

}  // namespace
}  // namespace bellman
