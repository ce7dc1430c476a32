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
  // A bound on ||V - V*||_inf that its stopping rule guarantees, for a
  // converged run. Value iteration and Gauss-Seidel stop after a sweep that
  // changed V by less than the tolerance t; both are gamma-contractions, so
  // ||V - V*|| <= gamma t / (1 - gamma). Modified policy iteration stops at a
  // Bellman residual ||T V - V|| < t, so ||V - V*|| <= t / (1 - gamma).
  // Policy iteration and the LP have no tolerance: their bound is the
  // residual's, ||T V - V|| / (1 - gamma) (Summary::value_error_bound).
  double error_bound = 0.0;
};

// Runs every planning algorithm the library lists on `mdp` with `options`
// (its algorithm field aside), the LP one once per LP backend built in. The
// one place that walks the library's lists of planners and backends and knows
// their stopping rules.
std::vector<PlannerRun> RunEveryPlanner(
    const bellman::Mdp& mdp, const bellman::PlanningOptions& options);

}  // namespace examples

#endif  // BELLMAN_EXAMPLES_EVERY_PLANNER_H_
