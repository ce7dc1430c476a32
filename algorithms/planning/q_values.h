#ifndef BELLMAN_ALGORITHMS_PLANNING_Q_VALUES_H_
#define BELLMAN_ALGORITHMS_PLANNING_Q_VALUES_H_

#include <span>
#include <vector>

#include "bellman/algorithms/planning/greedy.h"
#include "bellman/mdp/mdp.h"

namespace bellman {

// Q(s,a) = r(s,a) + gamma sum_s' P(s'|s,a) v(s') for every pair, from one
// pass over the model's CSR rows. State-major: q_s_a[s * A + a], so that a
// state's actions are adjacent (one row of a printed S x A table). A
// terminal state's rows are empty, so its Q-values are 0. An action not
// available in s has no Q-value: NaN (null in JSON). Throws
// InvalidInput unless v has one entry per state.
std::vector<double> QValues(const Mdp& mdp, std::span<const double> v,
                            double gamma);

// The action gap of each state: the best Q(s,.) minus the second best, from
// q_s_a as QValues lays it out. A gap within `tie_tolerance` is exactly 0,
// the rule by which the greedy policy calls actions tied (greedy.h), so that
// a state whose greedy action is a tie shows a gap of 0 and every other state
// a gap above the tolerance. Only available actions count; 0 on terminal
// states and where a single action is available.
std::vector<double> ActionGaps(const Mdp& mdp, std::span<const double> q_s_a,
                               double tie_tolerance = kDefaultTieTolerance);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNING_Q_VALUES_H_
