#ifndef BELLMAN_ALGORITHMS_PLANNING_GREEDY_H_
#define BELLMAN_ALGORITHMS_PLANNING_GREEDY_H_

#include <span>
#include <vector>

#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// Q-values within this much of the best count as tied. Sums of the same terms
// in a different order differ by a few ulps (about 1e-16 for values of order
// 1), while real differences on the worlds we solve are 1e-6 and larger; 1e-10
// separates them.
inline constexpr double kDefaultTieTolerance = 1e-10;

// The greedy policy of v: pi(s) = argmax_a r(s,a) + gamma sum_s' P(s'|s,a)
// v(s'). An action replaces the lowest-index best so far only if it is better
// by more than `tie_tolerance`, so ties go to the lowest action index (numpy's
// argmax, as in the course skeleton); only available actions are candidates.
// Terminal states get action 0.
// `threads` as in PlanningOptions (0: every core); the answer does not depend
// on it.
DeterministicPolicy PolicyFromValueFunction(
    const Mdp& mdp, std::span<const double> v, double gamma,
    double tie_tolerance = kDefaultTieTolerance, int threads = 0);

// ||T v - v||_inf for the Bellman optimality operator T.
double BellmanOptimalityResidual(const Mdp& mdp, std::span<const double> v,
                                 double gamma, int threads = 0);

// Both of the above in one pass over the model.
struct GreedyPolicyAndResidual {
  DeterministicPolicy policy;
  double residual = 0.0;
};
GreedyPolicyAndResidual GreedyPolicyWithResidual(
    const Mdp& mdp, std::span<const double> v, double gamma,
    double tie_tolerance = kDefaultTieTolerance, int threads = 0);

// Q(s, .) for one state; -infinity for an action not available in s (the
// backups' convention, Mdp::backup_rewards), so that it is never the best.
std::vector<double> ActionValues(const Mdp& mdp, std::span<const double> v,
                                 double gamma, int s);

// The actions within `tie_tolerance` of the best Q(s, .) under v.
std::vector<int> GreedyActions(const Mdp& mdp, std::span<const double> v,
                               double gamma, int s,
                               double tie_tolerance = kDefaultTieTolerance);

// Fractions of the non-terminal states on which `policy` agrees with
// `reference`: exactly (same action), and within ties (policy[s] is among the
// greedy actions of `reference_values`, the values `reference` was drawn from).
// Both are 1 when every state is terminal: no state disagrees.
struct PolicyAgreement {
  double exact = 0.0;
  double within_ties = 0.0;
  std::vector<int> disagreeing_states;  // within ties
};
PolicyAgreement ComparePolicies(const Mdp& mdp,
                                const DeterministicPolicy& policy,
                                const DeterministicPolicy& reference,
                                std::span<const double> reference_values,
                                double gamma, double tie_tolerance);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNING_GREEDY_H_
