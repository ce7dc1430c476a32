#ifndef BELLMAN_ALGORITHMS_PLANNING_ITERATION_SETTINGS_H_
#define BELLMAN_ALGORITHMS_PLANNING_ITERATION_SETTINGS_H_

#include <string>

namespace bellman {

// The checks every iterative algorithm's Options::IsValid shares: gamma in [0,
// 1] (gamma = 1 is then checked against the model), a positive finite
// tolerance, and at least one iteration. On failure sets *error to a sentence
// naming the setting.
bool IterationSettingsAreValid(double gamma, double tolerance,
                               int max_iterations, std::string* error);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNING_ITERATION_SETTINGS_H_
