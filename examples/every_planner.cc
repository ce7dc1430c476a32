#include "every_planner.h"

#include "bellman/algorithms/lp/lp_planning.h"
#include "bellman/backends/lp_registry.h"

namespace examples {
namespace {

double StoppingRuleBound(const bellman::PlanningOptions& options,
                         const bellman::Summary& summary) {
  const double gamma = options.gamma;
  switch (options.algorithm) {
    case bellman::PlanningAlgorithm::kValueIteration:
    case bellman::PlanningAlgorithm::kGaussSeidel:
      return gamma * options.tolerance / (1.0 - gamma);
    case bellman::PlanningAlgorithm::kModifiedPolicyIteration:
      return options.tolerance / (1.0 - gamma);
    case bellman::PlanningAlgorithm::kPolicyIteration:
    case bellman::PlanningAlgorithm::kLinearProgram:
      break;
  }
  return summary.value_error_bound;
}

PlannerRun Finish(std::string name, const bellman::PlanningOptions& options,
                  bellman::PlanningResult result) {
  const double bound = StoppingRuleBound(options, result.summary);
  return {std::move(name), std::move(result), bound};
}

}  // namespace

std::vector<PlannerRun> RunEveryPlanner(
    const bellman::Mdp& mdp, const bellman::PlanningOptions& options) {
  std::vector<PlannerRun> runs;
  for (const std::string& name : bellman::PlanningAlgorithmNames()) {
    bellman::PlanningOptions planner_options = options;
    planner_options.algorithm = bellman::ParsePlanningAlgorithm(name);
    if (planner_options.algorithm !=
        bellman::PlanningAlgorithm::kLinearProgram) {
      runs.push_back(
          Finish(name, planner_options, bellman::Plan(mdp, planner_options)));
      continue;
    }
    // Plan() has no LP solver; the LP planner takes one from the registry.
    for (const std::string& backend : bellman::AvailableLpBackends()) {
      runs.push_back(
          Finish(name + " " + backend, planner_options,
                 bellman::PlanByLinearProgram(
                     mdp, planner_options, *bellman::CreateLpSolver(backend))));
    }
  }
  return runs;
}

}  // namespace examples
