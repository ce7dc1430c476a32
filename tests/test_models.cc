#include "bellman/tests/test_models.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "bellman/worlds/world_registry.h"

namespace bellman::testing {

double MaxAbsDifference(const std::vector<double>& a,
                        const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double largest = 0.0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    largest = std::max(largest, std::abs(a[i] - b[i]));
  }
  return largest;
}

std::vector<NamedModel> WorldModels() {
  std::vector<NamedModel> models;
  for (const World& world : BuiltinWorlds()) {
    models.push_back({world.name, [&world] { return world.Build(); }});
  }
  // Through the registry, as --success-probability and --holes-terminal.
  ParameterValues gym;
  gym.Set("success-probability", 1.0 / 3.0);
  gym.Set("holes-terminal", true);
  models.push_back({"frozenlake8x8_gymnasium_holes_terminal",
                    [gym] { return FindWorld("frozenlake8x8").Build(gym); }});
  ParameterValues holes_terminal;
  holes_terminal.Set("holes-terminal", true);
  models.push_back({"frozenlake4x4_holes_terminal", [holes_terminal] {
                      return FindWorld("frozenlake4x4").Build(holes_terminal);
                    }});
  return models;
}

}  // namespace bellman::testing
