#ifndef BELLMAN_TESTS_RANDOM_MDP_H_
#define BELLMAN_TESTS_RANDOM_MDP_H_

#include <cstdint>

#include "bellman/mdp/mdp.h"

namespace bellman::testing {

// A random MDP for property tests: each (s, a) reaches `branching` distinct
// next states (drawn uniformly) with Dirichlet(1)-like weights, rewards uniform
// in [-1, 1] per transition, and the last `num_terminal` states terminal. Same
// seed, same MDP.
Mdp RandomMdp(int num_states, int num_actions, int branching, int num_terminal,
              uint64_t seed);

// RandomMdp(num_states, num_actions, ...) whose last action is a jackpot
// (every one of its rewards raised by 3, so that it beats every other action
// wherever it can be taken), then with action sets: the jackpot is not
// available in about half of the non-terminal states (state 0 among them),
// and in about a quarter of those states only one action is left. So the
// best action overall is unavailable where it counts, and a planner that
// ignored the mask would choose it. Same seed, same MDP.
Mdp RandomMaskedMdp(int num_states, int num_actions, int branching,
                    int num_terminal, uint64_t seed);

// The same model with every action available: an unavailable pair of
// `masked` becomes a self-loop paying `reward` (a large negative number).
// The law "unavailable = reward -infinity" says the two plan alike once the
// penalty is large enough.
Mdp PenalisedInsteadOfMasked(const Mdp& masked, double reward);

// A deterministic corridor 0 -> 1 -> ... -> n-1 with one action; entering the
// last state (terminal) pays 1. V(s) = gamma^(n-2-s) for s < n-1: a closed
// form.
Mdp Corridor(int n);
// The same corridor paying `reward` on every step: V(s) = reward (n-1-s) at
// gamma = 1, which overflows a double for a reward near its largest.
Mdp PayingCorridor(int n, double reward);

// The MDP drawn in mdp/mdp.h: S = 2, A = 2, state 1 terminal; from state 0
// action 0 stays with 0.25 (reward 0) or moves with 0.75 (reward 1), action
// 1 moves surely (reward -1). The file formats' worked examples.
Mdp StorageExample();

}  // namespace bellman::testing

#endif  // BELLMAN_TESTS_RANDOM_MDP_H_
