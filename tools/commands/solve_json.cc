#include "bellman/tools/commands/solve_json.h"

#include <utility>

#include "bellman/tools/cli/json_fields.h"

namespace bellman {

nlohmann::json SolveJsonHeader(nlohmann::json model_fields,
                               double build_seconds, const Planner& planner,
                               const PlanningOptions& options,
                               const Summary& summary, bool timings) {
  nlohmann::json json = std::move(model_fields);
  json.update({
      {"gamma", options.gamma},
      {"algorithm", summary.algorithm},
      // null where the run did not read the setting: --epsilon replaces the
      // tolerance, and the LP has its own limit.
      {"tolerance",
       planner.tolerance_meaning != nullptr && options.epsilon == 0.0
           ? nlohmann::json(options.tolerance)
           : nlohmann::json()},
      {"max_iterations", planner.uses_max_iterations
                             ? nlohmann::json(options.max_iterations)
                             : nlohmann::json()},
      {"iterations", summary.iterations},
      {"converged", summary.converged()},
      {"termination", TerminationName(summary.termination)},
      {"message", summary.message},
      {"last_change", NumberOrNull(summary.last_change)},
      {"change_history", summary.change_history},
      {"residual", NumberOrNull(summary.bellman_residual)},
      {"bound", NumberOrNull(summary.value_error_bound)},
      {"policy_loss_bound", NumberOrNull(summary.policy_loss_bound)},
  });
  if (timings) {
    json["seconds"] = summary.seconds;
    json["build_seconds"] = build_seconds;
  }
  if (planner.uses_evaluation_sweeps) {
    json["evaluation_sweeps"] = options.evaluation_sweeps;
  }
  if (options.epsilon > 0.0) json["epsilon"] = options.epsilon;
  return json;
}

}  // namespace bellman
