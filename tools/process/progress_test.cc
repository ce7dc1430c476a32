#include "bellman/tools/process/progress.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/worlds/frozen_lake.h"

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
  // Flat at a value whose logarithm is inexact, from a late first iteration:
  // nothing in the sums may tilt it.
  GeometricEstimate flat(1e-3);
  for (int k = 1000000; k < 1005000; ++k) {
    ASSERT_EQ(flat.TotalIterations(k, 0.3), 0.0) << k;
  }
}

// An infinite value is skipped, and the sums go on as if it had not come.
TEST(GeometricEstimateTest, SkipsAnInfiniteValue) {
  GeometricEstimate with_infinity(1e-6);
  GeometricEstimate without(1e-6);
  for (int k = 1; k <= 40; ++k) {
    const double value = std::pow(0.8, k);
    if (k == 20) {
      EXPECT_EQ(with_infinity.TotalIterations(
                    k, std::numeric_limits<double>::infinity()),
                0.0);
      continue;
    }
    EXPECT_EQ(with_infinity.TotalIterations(k, value),
              without.TotalIterations(k, value))
        << k;
  }
}

// A run long enough that the sums are thinned twice (past 1024 and 2048
// values) still fits its line to the last tenth alone: the values shrink by
// 0.999 a step for 1000 steps, then by 0.99, and once the tenth starts past
// the kink (from 1200 steps on: 0.9 x 1200 = 1080, less the stride of 2), the
// estimate is where the second rate crosses the tolerance.
TEST(GeometricEstimateTest, FitsTheLastTenthOfALongRun) {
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
    if (k >= 1200) {
      EXPECT_NEAR(total, std::floor(crossing) + 1, 1.0) << k;
    }
  }
}

// What the estimate replaced: the line through the last two values.
double TwoPointEstimate(int iteration, double previous, double value,
                        double tolerance) {
  const double factor = value / previous;
  if (!(factor > 0.0 && factor < 1.0)) return 0.0;
  if (value < tolerance) return iteration;
  return iteration + std::ceil(std::log(tolerance / value) / std::log(factor));
}

// On what value iteration records, on six 40x40 random lakes at gamma 0.99,
// over the second half of each run: the estimate moves by at most 2% of the
// run from one sweep to the next (0.6% at most here, where the line through
// the last two changes jumps by up to 21%), and its error, averaged over the
// lakes, is no more than a tenth above that line's (1.26% against 1.32%
// here): as accurate, and steady.
TEST(GeometricEstimateTest, PredictsValueIterationSteadily) {
  double error = 0.0;
  double two_point_error = 0.0;
  int counted = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(seed);
    const Mdp mdp = BuildFrozenLake(RandomLakeMap(40, 40, 0.1, seed), {});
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
        EXPECT_LE(std::abs(total - previous), 0.02 * sweeps) << k;
        error += std::abs(total - sweeps) / sweeps;
        two_point_error +=
            std::abs(TwoPointEstimate(k, changes[k - 2], changes[k - 1],
                                      options.tolerance) -
                     sweeps) /
            sweeps;
        ++counted;
      }
      previous = total;
    }
  }
  EXPECT_LE(error / counted, 1.1 * two_point_error / counted);
}

}  // namespace
}  // namespace bellman
