#ifndef BELLMAN_MDP_ANALYSIS_H_
#define BELLMAN_MDP_ANALYSIS_H_

#include <cstdint>
#include <vector>

#include "mdp/mdp.h"

namespace bellman {

// True when every policy, from every state, reaches a terminal state with
// probability
// 1. It is what makes gamma = 1 well-defined. Computed as the greatest set X of
// non-terminal states in which some action keeps all of its outcomes inside X:
// a policy that picks such actions stays in X forever, and if X is empty no
// policy can. O(iterations x entries), at most S iterations.
bool EveryPolicyTerminates(const Mdp& mdp);

// Flags of the states some policy reaches with positive probability from a
// state the start distribution puts mass on (those states included).
// O(states + entries).
std::vector<uint8_t> ReachableFromStart(const Mdp& mdp);

// Throws InvalidInput unless 0 <= gamma < 1, or gamma = 1 on an MDP where every
// policy terminates (the message says which states can avoid termination).
void CheckDiscount(const Mdp& mdp, double gamma);

}  // namespace bellman

#endif  // BELLMAN_MDP_ANALYSIS_H_
