#ifndef BELLMAN_ALGORITHMS_PLANNING_AVERAGE_REWARD_H_
#define BELLMAN_ALGORITHMS_PLANNING_AVERAGE_REWARD_H_

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "bellman/algorithms/planning/greedy.h"
#include "bellman/algorithms/planning/planning.h"
#include "bellman/algorithms/planning/summary.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// The average-reward criterion: the gain g^pi(s) = lim_{n->oo} (1/n)
// E[sum_{t<n} r_t | s_0 = s] and its optimum g*. A terminal state is an
// absorbing state paying 0, so its gain is 0.
//
// Relative value iteration on the aperiodicity transform of the model,
// P_tau = tau P + (1 - tau) I, which has the same gain under every policy:
//   W = T_tau V,  T_tau V(s) = (1 - tau) V(s) + max_a r(s,a) + tau (P V)(s,a),
//   stop when span(W - V) = max(W - V) - min(W - V) < tolerance,
//   else V <- W - W(reference_state).
// Whatever the model, min(W - V) <= g^pi(s) <= g*(s) <= max(W - V) in every
// state s, pi the greedy policy of V: the returned interval is certified.
// It narrows to a point, and the iteration converges, when the optimal gain
// is the same in every state and the transformed chain is aperiodic; tau < 1
// makes every chain aperiodic, and the gain is constant on a weakly
// communicating model (one closed set of states that a policy can make
// communicate, every other state transient under every policy), such as a
// unichain one. SolveAverageReward checks that the model is weakly
// communicating and refuses it otherwise. A periodic model at tau = 1 is
// not detected beforehand: its span stops shrinking and the run ends at the
// iteration limit, NOT CONVERGED.
//
// pymdptoolbox's RelativeValueIteration is tau = 1, reference_state S - 1,
// tolerance its epsilon and average_reward its gain_lower.
struct AverageRewardOptions {
  double tau = 0.5;  // in (0, 1]; 1: no transform. PlanningOptions' too.
  // span(T_tau V - V) to stop at: the width of the certified interval.
  double tolerance = 1e-3;
  int max_iterations = 1000;
  int reference_state = 0;  // where the relative values are 0
  double tie_tolerance = kDefaultTieTolerance;
  // Called after every sweep with its number and span, for a progress line.
  std::function<void(int iteration, double span)> on_iteration;

  bool IsValid(std::string* error) const;
};

struct AverageRewardResult {
  // min and max of T_tau V - V for the returned V: g* lies between them, and
  // so does the gain of `policy`.
  double gain_lower = std::numeric_limits<double>::quiet_NaN();
  double gain_upper = std::numeric_limits<double>::quiet_NaN();
  // The middle of the interval, within half its width of g*.
  double average_reward = std::numeric_limits<double>::quiet_NaN();
  // Relative values of the model itself (tau V), 0 at the reference state:
  // at convergence g + h(s) = max_a r(s,a) + (P h)(s,a) within the interval's
  // width. The bias up to a constant.
  std::vector<double> bias;
  DeterministicPolicy policy;  // greedy in V, ties to the lowest action
  // iterations = sweeps, last_change = the span of the last sweep;
  // kIterationLimit when the span stayed at or above the tolerance (the
  // interval still holds), kDiverged when values stopped being finite.
  Summary summary;
};

// Throws InvalidInput for invalid options, a reference state out of range,
// rewards beyond kLargestValue, and a model that is not weakly communicating
// (CheckWeaklyCommunicating).
AverageRewardResult SolveAverageReward(const Mdp& mdp,
                                       const AverageRewardOptions& options);

// Throws InvalidInput unless the model has exactly one maximal end component
// (a greatest set of states, with actions at each, that such actions never
// leave and that they connect): that is being weakly communicating. The
// message names a state in each of two components, which a policy can keep
// apart forever, their gains possibly unequal. A terminal state is a
// component by itself; a model with several components is accepted when all
// are terminal states (every policy terminates, gain 0 everywhere). O(rounds x
// entries): each round splits the strongly connected components of the actions
// left and removes at once everything that leads out of them, so rounds are few
// (at most S).
void CheckWeaklyCommunicating(const Mdp& mdp);

// The registry's relative-value-iteration planner (algorithms/planners.h):
// tau = options.aperiodicity, with the options' tolerance, max_iterations,
// tie_tolerance and on_iteration; gamma is not used. The result's values are
// the bias, its gain_lower and gain_upper the interval.
PlanningResult PlanRelativeValueIteration(const Mdp& mdp,
                                          const PlanningOptions& options);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNING_AVERAGE_REWARD_H_
