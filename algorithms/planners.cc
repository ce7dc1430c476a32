#include "bellman/algorithms/planners.h"

#include "bellman/algorithms/lp/lp_planning.h"
#include "bellman/algorithms/planning/average_reward.h"
#include "bellman/algorithms/planning/finite_horizon.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/name_table.h"
#include "bellman/mdp/base/strings.h"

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

// A planner of this library that needs nothing beyond its options.
template <PlanningResult (*kPlan)(const Mdp&, const PlanningOptions&)>
PlanningResult PlanWith(const Mdp& mdp, const PlanningOptions& options,
                        const PlannerLp&) {
  return kPlan(mdp, options);
}

// The simplex cannot stop early, so epsilon is what its answer's certificate
// must meet.
PlanningResult PlanByLp(const Mdp& mdp, const PlanningOptions& options,
                        const PlannerLp& lp) {
  PlanningResult result =
      PlanByLinearProgram(mdp, options, *lp.solver, lp.options, lp.result);
  Summary& summary = result.summary;
  if (options.epsilon > 0.0 && summary.converged() &&
      !(summary.value_error_bound <= options.epsilon)) {
    summary.termination = Termination::kFailed;
    summary.message = internal::StrFormat(
        "LP %s: its optimum is certified only to |V - V*| <= %s, above "
        "epsilon %s",
        lp.solver->name().c_str(),
        internal::FormatNumber(summary.value_error_bound).c_str(),
        internal::FormatNumber(options.epsilon).c_str());
    result.values.clear();
    result.policy.clear();
  }
  return result;
}

// The planners of Plan() take their names from its enum's table, so that a
// name is spelt once; a planner outside that enum spells its own here.
constexpr const char* kSweepChange = "sup-norm change of a sweep";

const Planner kPlanners[] = {
    {.name = PlanningAlgorithmName(PlanningAlgorithm::kValueIteration),
     .description = "V0 = 0, synchronous sweeps V <- TV (the course's)",
     .run = PlanBy<PlanningAlgorithm::kValueIteration>,
     .iteration_unit = "sweeps",
     .tolerance_meaning = kSweepChange,
     .uses_max_iterations = true,
     .uses_threads = true},
    {.name = PlanningAlgorithmName(PlanningAlgorithm::kGaussSeidel),
     .description = "the same sweeps in place, new values used at once",
     .run = PlanBy<PlanningAlgorithm::kGaussSeidel>,
     .iteration_unit = "sweeps",
     .tolerance_meaning = kSweepChange,
     .uses_max_iterations = true,
     .uses_threads = true},
    {.name = PlanningAlgorithmName(PlanningAlgorithm::kPolicyIteration),
     .description = "exact evaluation, switch to better actions only",
     .run = PlanBy<PlanningAlgorithm::kPolicyIteration>,
     .iteration_unit = "improvement steps",
     .uses_max_iterations = true,
     .uses_initial_policy = true,
     .uses_threads = true},
    {.name = PlanningAlgorithmName(PlanningAlgorithm::kModifiedPolicyIteration),
     .description = "greedy step, then --evaluation-sweeps T_pi sweeps",
     .run = PlanBy<PlanningAlgorithm::kModifiedPolicyIteration>,
     .iteration_unit = "improvement steps",
     .tolerance_meaning = "Bellman residual",
     .uses_max_iterations = true,
     .uses_evaluation_sweeps = true,
     .uses_threads = true},
    {.name = PlanningAlgorithmName(PlanningAlgorithm::kInexactPolicyIteration),
     .description = "PI, BiCGSTAB evaluations to 0.3 x the residual",
     .run = PlanBy<PlanningAlgorithm::kInexactPolicyIteration>,
     .iteration_unit = "improvement steps",
     .tolerance_meaning = "Bellman residual",
     .uses_max_iterations = true,
     .uses_initial_policy = true,
     .uses_threads = true},
    {.name = PlanningAlgorithmName(PlanningAlgorithm::kLinearProgram),
     .description = "the primal LP of V* on an LP backend",
     .run = PlanByLp,
     .iteration_unit = "simplex iterations",
     .needs_lp_solver = true,
     .epsilon_checks_answer_only = true},
    {.name = "finite-horizon",
     .description = "backward induction over --horizon decisions",
     .run = PlanWith<PlanFiniteHorizon>,
     .iteration_unit = "stages",
     .criterion = PlanningCriterion::kFiniteHorizon},
    {.name = "relative-value-iteration",
     .description = "the average reward, by sweeps of V <- TV - TV(0)",
     .run = PlanWith<PlanRelativeValueIteration>,
     .iteration_unit = "sweeps",
     .tolerance_meaning = "span of T V - V",
     .uses_max_iterations = true,
     .criterion = PlanningCriterion::kAverageReward},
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
