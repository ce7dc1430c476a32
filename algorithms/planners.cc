#include "bellman/algorithms/planners.h"

#include "bellman/algorithms/lp/lp_planning.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/name_table.h"

namespace bellman {
namespace {

// Plan() with its algorithm chosen, as a PlannerFunction.
template <PlanningAlgorithm kAlgorithm>
PlanningResult PlanBy(const Mdp& mdp, const PlanningOptions& options,
                      const PlannerLp&) {
  PlanningOptions chosen = options;
  chosen.algorithm = kAlgorithm;
  return Plan(mdp, chosen);
}

PlanningResult PlanByLp(const Mdp& mdp, const PlanningOptions& options,
                        const PlannerLp& lp) {
  return PlanByLinearProgram(mdp, options, *lp.solver, lp.options, lp.result);
}

// The planners of Plan() take their names from its enum's table, so that a
// name is spelt once; a planner outside that enum spells its own here.
constexpr const char* kSweepChange = "sup-norm change of a sweep";

const Planner kPlanners[] = {
    {PlanningAlgorithmName(PlanningAlgorithm::kValueIteration),
     "V0 = 0, synchronous sweeps V <- TV (the course's)",
     PlanBy<PlanningAlgorithm::kValueIteration>, "sweeps", kSweepChange, true,
     false, false},
    {PlanningAlgorithmName(PlanningAlgorithm::kGaussSeidel),
     "the same sweeps in place, new values used at once",
     PlanBy<PlanningAlgorithm::kGaussSeidel>, "sweeps", kSweepChange, true,
     false, false},
    {PlanningAlgorithmName(PlanningAlgorithm::kPolicyIteration),
     "exact evaluation, switch to better actions only",
     PlanBy<PlanningAlgorithm::kPolicyIteration>, "improvement steps", nullptr,
     true, false, false},
    {PlanningAlgorithmName(PlanningAlgorithm::kModifiedPolicyIteration),
     "greedy step, then --evaluation-sweeps T_pi sweeps",
     PlanBy<PlanningAlgorithm::kModifiedPolicyIteration>, "improvement steps",
     "Bellman residual", true, true, false},
    {PlanningAlgorithmName(PlanningAlgorithm::kLinearProgram),
     "the primal LP of V* on an LP backend", PlanByLp, "simplex iterations",
     nullptr, false, false, true},
};

}  // namespace

std::span<const Planner> Planners() { return kPlanners; }

std::vector<std::string> PlannerNames() {
  std::vector<std::string> names;
  for (const Planner& planner : kPlanners) names.push_back(planner.name);
  return names;
}

const Planner& FindPlanner(std::string_view name) {
  for (const Planner& planner : kPlanners) {
    if (name == planner.name) return planner;
  }
  throw InvalidInput(UnknownNameMessage("algorithm", name, PlannerNames()));
}

std::string PlannerNamesWhere(bool (*selected)(const Planner& planner)) {
  std::vector<std::string> names;
  for (const Planner& planner : kPlanners) {
    if (selected(planner)) names.push_back(planner.name);
  }
  return JoinNamesWithOr(names);
}

PlanningResult RunPlanner(const Planner& planner, const Mdp& mdp,
                          const PlanningOptions& options, const PlannerLp& lp) {
  if (planner.needs_lp_solver && lp.solver == nullptr) {
    throw InvalidInput(std::string("the ") + planner.name +
                       " algorithm needs an LP solver");
  }
  return planner.run(mdp, options, lp);
}

}  // namespace bellman
