#ifndef BELLMAN_TOOLS_CLI_JSON_FIELDS_H_
#define BELLMAN_TOOLS_CLI_JSON_FIELDS_H_

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bellman/tools/cli/model_source.h"

namespace bellman {

// JSON has no NaN or infinity: a number that does not exist (a bound at gamma =
// 1, a minimum over nothing) is null.
nlohmann::json NumberOrNull(double value);

// The fields that describe the model, shared by every command's JSON: world,
// num_states, num_actions, action_names, and for grid worlds grid {rows, cols,
// cells}.
nlohmann::json ModelJson(const LoadedModel& model);
// The same for a model called `name` that no command line loaded.
nlohmann::json ModelJson(const Mdp& mdp, const std::string& name);
// The same fields from their parts, for a model no process holds whole (the
// distributed engine's); `grid` may be null.
nlohmann::json ModelJson(const std::string& name, int num_states,
                         const std::vector<std::string>& action_names,
                         const GridLayout* grid);

// The entries of the world's own states (Mdp::num_shown_states) in an array
// that has `per_state` entries per state, state-major (1 for values and
// policies, A for theta_s_a). Every per-state output goes through it, so that
// a state of the model's own (the sink of a Gymnasium table) never reaches
// the user.
template <typename Container>
std::vector<typename Container::value_type> ShownStates(
    const Mdp& mdp, const Container& by_state, int per_state = 1) {
  const size_t shown = std::min(
      static_cast<size_t>(mdp.num_shown_states()) * per_state, by_state.size());
  return {by_state.begin(), by_state.begin() + shown};
}

}  // namespace bellman

#endif  // BELLMAN_TOOLS_CLI_JSON_FIELDS_H_
