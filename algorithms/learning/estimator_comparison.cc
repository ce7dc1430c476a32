#include "bellman/algorithms/learning/estimator_comparison.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "bellman/algorithms/planning/sampling.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/policy.h"

namespace bellman {

double ScaledNorm(std::span<const double> v) {
  double largest = 0.0;
  for (const double x : v) largest = std::max(largest, std::abs(x));
  if (largest == 0.0 || !std::isfinite(largest)) return largest;
  double sum = 0.0;
  for (const double x : v) sum += (x / largest) * (x / largest);
  return largest * std::sqrt(sum);
}

EstimatorComparison CompareGradientEstimators(const Mdp& mdp, int horizon,
                                              double gamma, int episodes,
                                              BaselineSource baseline,
                                              uint64_t seed) {
  const int S = mdp.num_states();
  const StochasticPolicy policy = UniformOverAvailableActions(mdp);
  EstimatorComparison comparison;
  comparison.exact = ComputeExactPolicyGradient(mdp, policy, horizon, gamma);
  const ExactPolicyGradient& exact = comparison.exact;
  Rng rng(seed);
  std::vector<double> td_values_s;
  std::vector<Episode> sampled;
  if (baseline == BaselineSource::kTd) {
    for (int k = 0; k < episodes; ++k) {
      sampled.push_back(SampleEpisode(mdp, policy, horizon, rng));
    }
    td_values_s = LearnTdBaseline(mdp, sampled, horizon, gamma);
    sampled.clear();
  }
  for (int k = 0; k < episodes; ++k) {
    sampled.push_back(SampleEpisode(mdp, policy, horizon, rng));
  }
  const Baseline b = baseline == BaselineSource::kExact
                         ? Baseline::TimeValues(exact.values_t_s, S)
                         : (baseline == BaselineSource::kTd
                                ? Baseline::StateValues(td_values_s)
                                : Baseline());
  comparison.exact_gradient_norm = ScaledNorm(exact.gradient_s_a);
  for (const std::string& name : GradientEstimatorNames()) {
    EstimatorComparison::Row row;
    row.estimator = ParseGradientEstimator(name);
    row.estimate =
        EstimatePolicyGradient(mdp, policy, sampled, row.estimator, b, gamma);
    std::vector<double> difference = row.estimate.mean_s_a;
    for (size_t i = 0; i < difference.size(); ++i) {
      difference[i] -= exact.gradient_s_a[i];
    }
    row.error_norm = ScaledNorm(difference);
    row.relative_error = comparison.exact_gradient_norm > 0.0
                             ? row.error_norm / comparison.exact_gradient_norm
                             : NAN;
    comparison.rows.push_back(std::move(row));
  }
  return comparison;
}

}  // namespace bellman
