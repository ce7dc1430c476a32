#ifndef BELLMAN_MDP_ANALYSIS_H_
#define BELLMAN_MDP_ANALYSIS_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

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

// gamma = 1 as a stochastic shortest path (Bertsekas & Tsitsiklis 1991,
// "An analysis of stochastic shortest path problems"). A policy is proper when
// it reaches a terminal state with probability 1 from every state. V* is then
// finite, the unique fixed point of T, reached by value iteration from any
// start and by policy iteration from a proper policy, when
//   (a) a proper policy exists, and
//   (b) every improper policy has the value -infinity from some state.
// (a) holds iff a terminal state can be reached from every state by some
// choice of actions (the policy of ProperPolicy is then proper). (b) is
// checked by the sufficient condition that every action of every end
// component (a set of non-terminal states with, in each, actions whose
// outcomes all stay in the set, under which the set is strongly connected)
// has an expected reward < 0: an improper policy stays for ever, with
// positive probability, in a closed class of such actions and loses at
// least the smallest of those losses per step. A model whose improper
// policies lose only on average over a cycle (+1 then -2) is refused too.
// Every policy terminates iff no end component exists, and then (b) holds.

// A policy that reaches a terminal state from every state: at each state, an
// action that has an outcome one step nearer to a terminal state in the
// graph of every action's outcomes. Throws InvalidInput (condition (a) above)
// naming how many states and the first from which no policy does.
// O(states + entries).
DeterministicPolicy ProperPolicy(const Mdp& mdp);

// Throws InvalidInput unless (a) and (b) above hold; the message for (b)
// names a state, an action with reward >= 0 in an end component and the
// number of states of that component. O(iterations x entries), each
// iteration a strongly connected decomposition, at most S iterations.
void CheckStochasticShortestPath(const Mdp& mdp);

// Throws InvalidInput unless 0 <= gamma < 1, or gamma = 1 on a stochastic
// shortest path (CheckStochasticShortestPath). Then checks
// CheckValueRange(mdp, gamma): every planner calls this before it starts.
void CheckDiscount(const Mdp& mdp, double gamma);

// Whether the policy that takes action a in state s with positive probability
// where `takes(s, a)` reaches a terminal state from every state: whether
// every state reaches one in the graph of those actions' outcomes (a finite
// chain is absorbed with probability 1 iff absorption is reachable from
// everywhere). O(states x actions + entries).
bool PolicyTerminates(const Mdp& mdp,
                      const std::function<bool(int s, int a)>& takes);

// What an evaluator checks before it evaluates a policy: 0 <= gamma <= 1,
// CheckValueRange(mdp, gamma), and at gamma = 1 that the policy reaches a
// terminal state from every state (PolicyTerminates). The message names how
// many states and the first from which it never does.
void CheckPolicyDiscount(const Mdp& mdp, double gamma,
                         const std::function<bool(int s, int a)>& takes);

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
