#include "bellman/algorithms/planning/iteration_settings.h"

#include <cmath>

#include "bellman/mdp/base/strings.h"

namespace bellman {

bool IterationSettingsAreValid(double gamma, double tolerance,
                               int max_iterations, std::string* error) {
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    *error = "gamma must be in [0, 1], got " + internal::FormatNumber(gamma);
    return false;
  }
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    *error = "tolerance must be a positive number, got " +
             internal::FormatNumber(tolerance);
    return false;
  }
  if (max_iterations < 1) {
    *error = internal::StrFormat("max iterations must be at least 1, got %d",
                                 max_iterations);
    return false;
  }
  return true;
}

}  // namespace bellman
