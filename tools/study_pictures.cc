#include "tools/study_pictures.h"

#include <algorithm>
#include <cmath>

namespace bellman {

CurvePicture LearningCurvePicture(const std::string& title,
                                  std::span<const LearningRun> runs,
                                  double optimum) {
  // Initialised whole: assigning the labels one by one makes GCC 12 warn,
  // wrongly, of an overlapping copy (-Wrestrict).
  CurvePicture picture{.title = title,
                       .x_label = "gradient steps",
                       .y_label = "J",
                       .log_x = false,
                       .log_y = false,
                       .curves = {}};
  double last = 0.0;
  for (const LearningRun& run : runs) {
    Curve learned{run.name, {}, {}};
    for (const LearningCurvePoint& point : run.result->learning_curve) {
      if (std::isnan(point.exact_objective)) continue;
      learned.x.push_back(point.iteration);
      learned.y.push_back(point.exact_objective);
    }
    if (!run.result->learning_curve.empty()) {
      last =
          std::max<double>(last, run.result->learning_curve.back().iteration);
    }
    picture.curves.push_back(std::move(learned));
  }
  picture.curves.push_back(
      {"finite-horizon optimum", {0.0, last}, {optimum, optimum}});
  return picture;
}

GridPicture IrlRewardPicture(const std::string& title,
                             std::span<const double> reward,
                             const DeterministicPolicy& replanned,
                             const PolicyAgreement& agreement) {
  GridPicture picture;
  picture.title = title;
  picture.value_label = "R(s)";
  picture.values = reward;
  picture.policy = &replanned;
  picture.framed_states = agreement.disagreeing_states;
  picture.framed_label = "re-planned action differs from the expert's";
  return picture;
}

CurvePicture IrlPathPicture(const std::string& title,
                            std::span<const IrlPathPoint> path) {
  Curve objective{"LP objective", {}, {}};
  Curve norm{"‖R‖₁", {}, {}};
  for (const IrlPathPoint& point : path) {
    objective.x.push_back(point.l1);
    objective.y.push_back(point.objective);
    norm.x.push_back(point.l1);
    norm.y.push_back(point.reward_l1_norm);
  }
  CurvePicture picture;
  picture.title = title;
  picture.x_label = "lambda, the weight of ‖R‖₁";
  picture.curves = {std::move(objective), std::move(norm)};
  return picture;
}

}  // namespace bellman
