#ifndef BELLMAN_TOOLS_LEARNING_CURVE_H_
#define BELLMAN_TOOLS_LEARNING_CURVE_H_

#include <string>

#include "algorithms/policy_gradient.h"
#include "tools/picture.h"

namespace bellman {

// The picture of a policy-gradient run, for `bellman pg --plot` and the
// report: the exact J at the points where the run recorded it, against the
// finite-horizon optimum as a line over the same steps.
CurvePicture LearningCurvePicture(const std::string& title,
                                  const PolicyGradientResult& result,
                                  double optimum);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_LEARNING_CURVE_H_
