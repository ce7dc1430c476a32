#ifndef BELLMAN_TOOLS_DRAWING_STUDY_PICTURES_H_
#define BELLMAN_TOOLS_DRAWING_STUDY_PICTURES_H_

#include <span>
#include <string>
#include <vector>

#include "bellman/algorithms/learning/policy_gradient.h"
#include "bellman/algorithms/lp/irl.h"
#include "bellman/algorithms/planning/greedy.h"
#include "bellman/tools/drawing/grid_picture.h"
#include "bellman/tools/drawing/line_chart.h"

namespace bellman {

// The pictures that both a command's --plot and the report draw, made in one
// place so that the two show the same thing.

// Policy-gradient training runs on one plot, e.g. one per estimator: the gap
// J* - J of the exact J to the finite-horizon optimum J* at the points where
// each run recorded it, on a log axis, where the last percent of the climb
// takes as much room as the first steps. The gap of an exact J cannot be
// negative; one at or below 0 (the optimum within round-off) is drawn on the
// bottom edge.
struct LearningRun {
  std::string name;
  const PolicyGradientResult* result = nullptr;
};
CurvePicture LearningCurvePicture(const std::string& title,
                                  std::span<const LearningRun> runs,
                                  double optimum);

// IRL's recovered reward as the cells' colour on a signed scale (0 in the
// middle), the policy re-planned on it as one arrow per cell, and a frame on
// each of `agreement.disagreeing_states`: where the expert's action is not
// among the best actions under R, so that the re-planned action beats it and
// no tie explains the difference. Their number is (1 - within_ties) times the
// non-terminal states. The picture keeps pointers into its arguments.
GridPicture IrlRewardPicture(const std::string& title,
                             std::span<const double> reward,
                             const DeterministicPolicy& replanned,
                             const PolicyAgreement& agreement);

// The l1 path of IRL: the LP objective and ||R||_1 against lambda.
CurvePicture IrlPathPicture(const std::string& title,
                            std::span<const IrlPathPoint> path);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_DRAWING_STUDY_PICTURES_H_
