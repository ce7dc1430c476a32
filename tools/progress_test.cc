#include "tools/progress.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "algorithms/planning.h"
#include "mdp/random.h"
#include "worlds/frozen_lake.h"

namespace bellman {
namespace {

// The first iteration (counting from 1) whose value is below the tolerance:
// what the estimate predicts.
int StoppingIteration(const std::vector<double>& values, double tolerance) {
  for (size_t k = 0; k < values.size(); ++k) {
    if (values[k] < tolerance) return static_cast<int>(k) + 1;
  }
  return static_cast<int>(values.size()) + 1;
}

TEST(GeometricEstimateTest, IsExactOnAGeometricSequence) {
  const double tolerance = 1e-6;
  std::vector<double> values;
  for (double v = 0.7; v >= 1e-9; v *= 0.8) values.push_back(v);
  const int stop = StoppingIteration(values, tolerance);
  GeometricEstimate estimate(tolerance);
  EXPECT_EQ(estimate.TotalIterations(1, values[0]), 0.0) << "one value";
  for (int k = 2; k < stop; ++k) {
    EXPECT_EQ(estimate.TotalIterations(k, values[k - 1]), stop) << k;
  }
  EXPECT_EQ(estimate.TotalIterations(stop, values[stop - 1]), stop);
}

TEST(GeometricEstimateTest, IsUnknownUntilTheValuesShrink) {
  GeometricEstimate estimate(1e-3);
  EXPECT_EQ(estimate.TotalIterations(1, 1.0), 0.0);
  EXPECT_EQ(estimate.TotalIterations(2, 1.0), 0.0);
  EXPECT_EQ(estimate.TotalIterations(3, 2.0), 0.0);
  EXPECT_EQ(estimate.TotalIterations(4, std::nan("")), 0.0);
}

// A run long enough that the sums are thinned three times (past 1024, 2048
// and 4096 values) still fits its line to the later half alone: the values
// shrink by 0.999 a step for 1000 steps, then by 0.99, and from 2100 steps on
// (the half then starts past the kink, by more than the stride of 8) the
// estimate is where the second rate crosses the tolerance.
TEST(GeometricEstimateTest, FitsTheLaterHalfOfALongRun) {
  const double tolerance = 1e-30;
  const int kink = 1000;
  const auto log_value = [&](int k) {
    return k <= kink ? k * std::log(0.999)
                     : kink * std::log(0.999) + (k - kink) * std::log(0.99);
  };
  const double crossing =
      kink + (std::log(tolerance) - log_value(kink)) / std::log(0.99);
  ASSERT_GT(crossing, 5000);
  GeometricEstimate estimate(tolerance);
  for (int k = 1; k <= 5000; ++k) {
    const double total = estimate.TotalIterations(k, std::exp(log_value(k)));
    if (k >= 2100) {
      EXPECT_NEAR(total, std::floor(crossing) + 1, 1.0) << k;
    }
  }
}

// Each value off the geometric trend 0.97^k by up to a factor 2 either way,
// as value iteration's change on a random lake can be from one sweep to the
// next: over the second half of the run, every estimate is within 10% of
// where the trend crosses the tolerance (the slope from 150 points has a
// standard error of 7%, carried over the 150 to go). A line through the last
// two values alone would be off by up to log(4) / -log(0.97), 45 iterations
// (15% of the run), at every step.
TEST(GeometricEstimateTest, FollowsTheTrendOfAWobblingSequence) {
  const double tolerance = 1e-4;
  const double rate = 0.97;
  const double trend_crossing = std::log(tolerance) / std::log(rate);
  Rng rng(20261215);
  std::uniform_real_distribution<double> wobble(-1.0, 1.0);
  GeometricEstimate estimate(tolerance);
  for (int k = 1; k < trend_crossing; ++k) {
    const double value = std::pow(rate, k) * std::exp2(wobble(rng));
    const double total = estimate.TotalIterations(k, value);
    if (value >= tolerance && k >= trend_crossing / 2) {
      EXPECT_NEAR(total, trend_crossing, 0.1 * trend_crossing) << k;
    }
  }
}

// On what value iteration records, on a 40x40 random lake at gamma 0.99, over
// the second half of the run: the estimate moves by at most 1% of the sweeps
// from one sweep to the next, so the line does not flicker (a line through the
// last two changes jumps by up to 560 of the 640 here), and it stays within 15%
// of the sweeps taken (the contraction rate drifts as the run goes on, so a
// trend from earlier sweeps misjudges the count a little).
TEST(GeometricEstimateTest, PredictsValueIterationSteadily) {
  const Mdp mdp = BuildFrozenLake(RandomLakeMap(40, 40, 0.1, 7), {});
  PlanningOptions options;
  options.gamma = 0.99;
  options.tolerance = 1e-10;
  options.max_iterations = 100000;
  std::vector<double> changes;
  options.on_iteration = [&changes](int, double change) {
    changes.push_back(change);
  };
  const PlanningResult result = Plan(mdp, options);
  ASSERT_EQ(result.summary.termination, Termination::kConverged);
  const int sweeps = result.summary.iterations;
  ASSERT_EQ(static_cast<int>(changes.size()), sweeps);
  GeometricEstimate estimate(options.tolerance);
  double previous = 0.0;
  for (int k = 1; k <= sweeps; ++k) {
    const double total = estimate.TotalIterations(k, changes[k - 1]);
    if (k > sweeps / 2) {
      EXPECT_NEAR(total, sweeps, 0.15 * sweeps) << k;
      EXPECT_LE(std::abs(total - previous), 0.01 * sweeps) << k;
    }
    previous = total;
  }
}

}  // namespace
}  // namespace bellman
