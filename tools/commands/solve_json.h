#ifndef BELLMAN_TOOLS_COMMANDS_SOLVE_JSON_H_
#define BELLMAN_TOOLS_COMMANDS_SOLVE_JSON_H_

#include <nlohmann/json.hpp>

#include "bellman/algorithms/planners.h"
#include "bellman/algorithms/planning/planning.h"

namespace bellman {

// solve's JSON without the solution arrays: `model_fields` (ModelJson) and
// the fields of the run; the wall-clock ones (`build_seconds`, the summary's
// seconds) only when `timings`. Both engines write it.
nlohmann::json SolveJsonHeader(nlohmann::json model_fields,
                               double build_seconds, const Planner& planner,
                               const PlanningOptions& options,
                               const Summary& summary, bool timings);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_COMMANDS_SOLVE_JSON_H_
