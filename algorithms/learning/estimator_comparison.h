#ifndef BELLMAN_ALGORITHMS_LEARNING_ESTIMATOR_COMPARISON_H_
#define BELLMAN_ALGORITHMS_LEARNING_ESTIMATOR_COMPARISON_H_

#include <cstdint>
#include <span>
#include <vector>

#include "bellman/algorithms/learning/policy_gradient.h"
#include "bellman/mdp/mdp.h"

namespace bellman {

// The course's three Monte-Carlo estimators of grad J at the uniform policy
// (theta = 0), each on the same K episodes, against the exact gradient: what
// `bellman pg --check` prints and Python's pg_check returns.
struct EstimatorComparison {
  struct Row {
    GradientEstimator estimator = GradientEstimator::kFullReturn;
    GradientEstimate estimate;
    // ||mean - grad J||, and that over ||grad J|| (NaN where that is 0).
    double error_norm = 0.0;
    double relative_error = 0.0;
  };
  ExactPolicyGradient exact;
  double exact_gradient_norm = 0.0;
  std::vector<Row> rows;  // in the order of GradientEstimatorNames()
};

// The 2-norm, scaled by the largest entry so that vectors beyond 1e154,
// whose squares overflow, still have one.
double ScaledNorm(std::span<const double> v);

// `episodes` (>= 2) episodes of `horizon` steps sampled from the uniform
// policy with `seed`; the baseline of eq. 10 is the exact V_t (kExact), a TD
// baseline learned from as many episodes sampled before and independent of
// them (kTd), or else 0 (kStateValues has no values here). Throws
// InvalidInput for a horizon below 1, a gamma outside (0, 1] or fewer than 2
// episodes.
EstimatorComparison CompareGradientEstimators(const Mdp& mdp, int horizon,
                                              double gamma, int episodes,
                                              BaselineSource baseline,
                                              uint64_t seed);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_LEARNING_ESTIMATOR_COMPARISON_H_
