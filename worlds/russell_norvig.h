#ifndef BELLMAN_WORLDS_RUSSELL_NORVIG_H_
#define BELLMAN_WORLDS_RUSSELL_NORVIG_H_

#include "bellman/mdp/mdp.h"
#include "bellman/worlds/world_registry.h"

namespace bellman {

// Russell & Norvig's 4x3 world (Artificial Intelligence: A Modern Approach,
// chapter 17, Figure 17.1), the classic stochastic shortest path:
//
//   y=3   .   .   .  +1        columns x = 1..4 from the left,
//   y=2   .   #   .  -1        rows y = 1..3 from the bottom,
//   y=1   S   .   .   .        # a wall, S the start (1,1)
//
// Actions left, down, right, up (the lake's order). The intended move
// happens with probability 0.8 and each perpendicular one with 0.1; a move
// into the wall or off the grid stays put. Every step pays -0.04, and a step
// into +1 or -1 pays that too; both end the episode. At gamma = 1 the value
// of a state is the book's utility U(s) (its R(s) of -0.04 paid in each
// non-terminal state, and +1 or -1 on arrival), e.g. U(1,1) = 0.705.
//
// State = row * 4 + column with row 0 at the top (the grid layout's order),
// named by the book's "(x,y)". The wall is a state of its own that no move
// enters, terminal so that its value is 0 and it needs no action.
Mdp BuildRussellNorvig4x3();

// The registry's row: "aima4x3", no options.
World RussellNorvigWorld();

}  // namespace bellman

#endif  // BELLMAN_WORLDS_RUSSELL_NORVIG_H_
