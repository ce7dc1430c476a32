#ifndef BELLMAN_ALGORITHMS_PLANNERS_H_
#define BELLMAN_ALGORITHMS_PLANNERS_H_

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/backends/lp_solver.h"
#include "bellman/mdp/mdp.h"

namespace bellman {

// What a planner that solves a linear program is given beyond the model and
// the PlanningOptions; the others ignore it.
struct PlannerLp {
  const LpSolver* solver = nullptr;
  LpOptions options;
  LpResult* result = nullptr;  // receives the backend's result when not null
};

using PlannerFunction = PlanningResult (*)(const Mdp& mdp,
                                           const PlanningOptions& options,
                                           const PlannerLp& lp);

// What a planner optimises, which decides what its PlanningResult holds.
enum class PlanningCriterion {
  // E[sum_t gamma^t r_t] over an endless horizon: values are V*, with the
  // Summary's bounds.
  kDiscounted,
  // H decisions (PlanningOptions::horizon): values and policy of the first,
  // the stage arrays of every stage; exact.
  kFiniteHorizon,
  // The gain (no gamma): values are the bias, gain_lower and gain_upper its
  // certified interval.
  kAverageReward,
};

// One planning algorithm: what a command line, a test or a report needs to
// offer it, run it and say what it did. PlanningOptions::algorithm is Plan()'s
// own choice among the planners of bellman::planning; `run` ignores it.
struct Planner {
  const char* name = nullptr;         // the --algorithm value, kebab-case
  const char* description = nullptr;  // for --help, at most 50 characters
  PlannerFunction run = nullptr;
  // What Summary::iterations counts, plural: "sweeps", "improvement steps".
  const char* iteration_unit = nullptr;
  // What PlanningOptions::tolerance bounds ("sup-norm change of a sweep",
  // "Bellman residual"), or null where the planner stops on another rule. A
  // planner stopping on the tolerance converges geometrically, so that a
  // progress line can estimate its count.
  const char* tolerance_meaning = nullptr;
  bool uses_max_iterations = false;
  bool uses_evaluation_sweeps = false;  // PlanningOptions::evaluation_sweeps
  bool uses_initial_policy = false;     // PlanningOptions::initial_policy
  // PlanningOptions::threads: its sweeps are the threaded kernels.
  bool uses_threads = false;
  bool needs_lp_solver = false;  // PlannerLp::solver must be set
  // PlanningOptions::epsilon: every planner stops as soon as its certified
  // bound ||V - V*||_inf is within it, except one that cannot stop early (a
  // simplex), which instead refuses an answer certified only above it
  // (Termination::kFailed).
  bool epsilon_checks_answer_only = false;
  PlanningCriterion criterion = PlanningCriterion::kDiscounted;
};

// Every planning algorithm, the only list of them: solve's --help, parsing,
// option scopes and progress, and the tests of every planner read it.
std::span<const Planner> Planners();
std::vector<std::string> PlannerNames();
// Throws InvalidInput naming the valid algorithms.
const Planner& FindPlanner(std::string_view name);
// The names of the planners for which `selected` holds, "a, b or c", for
// messages about which algorithms an option applies to.
std::string PlannerNamesWhere(bool (*selected)(const Planner& planner));

// planner.run, which checks the options; throws InvalidInput for a planner
// that needs an LP solver when lp.solver is null.
PlanningResult RunPlanner(const Planner& planner, const Mdp& mdp,
                          const PlanningOptions& options,
                          const PlannerLp& lp = {});

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNERS_H_
