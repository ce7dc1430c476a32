#ifndef BELLMAN_TOOLS_STUDY_PICTURES_H_
#define BELLMAN_TOOLS_STUDY_PICTURES_H_

#include <span>
#include <string>
#include <vector>

#include "algorithms/greedy.h"
#include "algorithms/policy_gradient.h"
#include "tools/picture.h"

namespace bellman {

// The pictures that both a command's --plot and the report draw, made in one
// place so that the two show the same thing.

// Policy-gradient training runs on one plot, e.g. one per estimator: the exact
// J at the points where each run recorded it, against the finite-horizon
// optimum as a line over the same steps.
struct LearningRun {
  std::string name;
  const PolicyGradientResult* result = nullptr;
};
CurvePicture LearningCurvePicture(const std::string& title,
                                  std::span<const LearningRun> runs,
                                  double optimum);

// IRL's recovered reward as the cells' colour, the policy re-planned on it as
// arrows, and the states where that policy really (beyond ties) differs from
// the expert's framed. The picture keeps pointers into its arguments.
GridPicture IrlRewardPicture(const std::string& title,
                             std::span<const double> reward,
                             const DeterministicPolicy& replanned,
                             const PolicyAgreement& agreement);

// The l1 path of IRL: the LP objective and ||R||_1 against lambda.
struct IrlPathPoint {
  double l1 = 0.0;
  double objective = 0.0;
  double reward_l1_norm = 0.0;
};
CurvePicture IrlPathPicture(const std::string& title,
                            std::span<const IrlPathPoint> path);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_STUDY_PICTURES_H_
