#ifndef BELLMAN_EXAMPLES_EVERY_PLANNER_H_
#define BELLMAN_EXAMPLES_EVERY_PLANNER_H_

#include <string>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/mdp/mdp.h"

namespace examples {

struct PlannerRun {
  std::string name;  // "value-iteration", ..., "lp glpk", "lp clp"
  bellman::PlanningResult result;
  // The bound on ||V - V*||_inf the planner claims for what it returned
  // (Summary::value_error_bound, eps / (1 - gamma) from the Bellman residual
  // eps = ||T V - V||_inf). The example holds the claims to each other: two
  // runs may differ by at most the sum of theirs.
  double error_bound = 0.0;
};

// Runs every registered planner on `mdp` with `options` (its algorithm field
// aside), one that solves an LP once per LP backend built in.
std::vector<PlannerRun> RunEveryPlanner(
    const bellman::Mdp& mdp, const bellman::PlanningOptions& options);

}  // namespace examples

#endif  // BELLMAN_EXAMPLES_EVERY_PLANNER_H_
