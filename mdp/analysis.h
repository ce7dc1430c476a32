#ifndef BELLMAN_MDP_ANALYSIS_H_
#define BELLMAN_MDP_ANALYSIS_H_

#include <cstdint>
#include <limits>
#include <vector>

#include "bellman/mdp/mdp.h"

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
// Then checks CheckValueRange(mdp, gamma): every planner and evaluator calls
// this before it starts.
void CheckDiscount(const Mdp& mdp, double gamma);

// The largest |value| the algorithms let a model have. Below it, a backup r +
// gamma V, the difference of two values (a residual, a TD error) and a few
// sums of those stay finite; a value near the largest double leaves no such
// room (2 V overflows).
inline constexpr double kLargestValue = std::numeric_limits<double>::max() / 16;

// A horizon of no end, for CheckValueRange.
inline constexpr int kEndlessHorizon = 0;

// Throws InvalidInput when rewards could sum to more than kLargestValue /
// headroom: R = max |r(s,a,s')| (over the stored outcomes, which sampling can
// draw, and the expected r(s,a)) times sum_{t<H} gamma^t, which is R / (1 -
// gamma) for an endless horizon and R H for gamma = 1. The message names the
// largest reward, its state, action and next state, and gamma. An algorithm
// whose sums go beyond one value (a gradient summed over the steps of many
// episodes, a squared error) passes how many values' worth as `headroom`
// >= 1. gamma = 1 with no horizon has no such bound: the value is R times the
// expected steps to termination, so the algorithms check their iterates
// instead.
void CheckValueRange(const Mdp& mdp, double gamma,
                     int horizon = kEndlessHorizon, double headroom = 1.0);

}  // namespace bellman

#endif  // BELLMAN_MDP_ANALYSIS_H_
