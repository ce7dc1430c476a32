#include "bellman/tools/cli/json_fields.h"

#include <cmath>
#include <string>
#include <vector>

namespace bellman {

nlohmann::json NumberOrNull(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json ModelJson(const LoadedModel& model) {
  return ModelJson(model.mdp, model.name);
}

nlohmann::json ModelJson(const Mdp& mdp, const std::string& name) {
  std::vector<std::string> action_names;
  for (int a = 0; a < mdp.num_actions(); ++a)
    action_names.push_back(mdp.action_name(a));
  return ModelJson(name, mdp.num_shown_states(), action_names,
                   mdp.grid() ? &*mdp.grid() : nullptr);
}

nlohmann::json ModelJson(const std::string& name, int num_states,
                         const std::vector<std::string>& action_names,
                         const GridLayout* grid) {
  nlohmann::json json = {
      {"world", name},
      {"num_states", num_states},
      {"num_actions", action_names.size()},
      {"action_names", action_names},
  };
  if (grid != nullptr) {
    std::vector<std::string> rows;
    for (int r = 0; r < grid->rows; ++r) {
      rows.emplace_back(
          grid->cells.begin() + static_cast<size_t>(r) * grid->cols,
          grid->cells.begin() + static_cast<size_t>(r + 1) * grid->cols);
    }
    json["grid"] = {
        {"rows", grid->rows}, {"cols", grid->cols}, {"cells", rows}};
  }
  return json;
}

}  // namespace bellman
