#include "bellman/tools/drawing/study_pictures.h"

#include <cmath>

#include "bellman/mdp/base/strings.h"

namespace bellman {

CurvePicture LearningCurvePicture(const std::string& title,
                                  std::span<const LearningRun> runs,
                                  double optimum) {
  // Initialised whole: assigning the labels one by one makes GCC 12 warn,
  // wrongly, of an overlapping copy (-Wrestrict).
  CurvePicture picture{
      .title = title,
      .x_label = "gradient steps",
      .y_label = internal::StrFormat(
          "J* − J, the gap to the finite-horizon optimum J* = %.4g", optimum),
      .log_x = false,
      .log_y = true,
      .curves = {}};
  for (const LearningRun& run : runs) {
    Curve gap{run.name, {}, {}};
    for (const LearningCurvePoint& point : run.result->learning_curve) {
      if (std::isnan(point.exact_objective)) continue;
      gap.x.push_back(point.iteration);
      gap.y.push_back(optimum - point.exact_objective);
    }
    picture.curves.push_back(std::move(gap));
  }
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
  picture.scale = ValueScale::kSigned;
  picture.policy = &replanned;
  picture.framed_states = agreement.disagreeing_states;
  picture.framed_label = "the expert's action is not best under R (no tie)";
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
  picture.y_label = "LP objective and ‖R‖₁";
  picture.curves = {std::move(objective), std::move(norm)};
  return picture;
}

}  // namespace bellman
