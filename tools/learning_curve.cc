#include "tools/learning_curve.h"

#include <cmath>

namespace bellman {

CurvePicture LearningCurvePicture(const std::string& title,
                                  const PolicyGradientResult& result,
                                  double optimum) {
  Curve learned{"exact J of the policy", {}, {}};
  for (const LearningCurvePoint& point : result.learning_curve) {
    if (std::isnan(point.exact_objective)) continue;
    learned.x.push_back(point.iteration);
    learned.y.push_back(point.exact_objective);
  }
  const double last = result.learning_curve.empty()
                          ? 0.0
                          : result.learning_curve.back().iteration;
  CurvePicture picture;
  picture.title = title;
  picture.x_label = "gradient steps";
  picture.y_label = "J";
  picture.curves = {
      std::move(learned),
      {"finite-horizon optimum", {0.0, last}, {optimum, optimum}}};
  return picture;
}

}  // namespace bellman
