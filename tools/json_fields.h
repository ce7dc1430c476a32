#ifndef BELLMAN_TOOLS_JSON_FIELDS_H_
#define BELLMAN_TOOLS_JSON_FIELDS_H_

#include <nlohmann/json.hpp>

#include "tools/model_source.h"

namespace bellman {

// JSON has no NaN or infinity: a number that does not exist (a bound at gamma =
// 1, a minimum over nothing) is null.
nlohmann::json NumberOrNull(double value);

// The fields that describe the model, shared by every command's JSON: world,
// num_states, num_actions, action_names, and for grid worlds grid {rows, cols,
// cells}.
nlohmann::json ModelJson(const LoadedModel& model);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_JSON_FIELDS_H_
