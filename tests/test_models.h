#ifndef BELLMAN_TESTS_TEST_MODELS_H_
#define BELLMAN_TESTS_TEST_MODELS_H_

#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "bellman/mdp/mdp.h"

namespace bellman::testing {

// A model for a parameterised test, built when the test runs; the name is the
// test's suffix.
struct NamedModel {
  std::string name;
  std::function<Mdp()> build;
};

inline std::ostream& operator<<(std::ostream& os, const NamedModel& model) {
  return os << model.name;
}

// ||a - b||_inf; a test failure (not an exception) when the sizes differ.
double MaxAbsDifference(const std::vector<double>& a,
                        const std::vector<double>& b);

// Every built-in world at its defaults, and the lakes with Gymnasium's rules
// (success 1/3 and holes terminal on the 8x8; holes terminal on the 4x4), which
// exercise terminal holes and three equal outcomes. Suites add their own
// models.
std::vector<NamedModel> WorldModels();

}  // namespace bellman::testing

#endif  // BELLMAN_TESTS_TEST_MODELS_H_
