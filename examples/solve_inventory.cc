// The inventory world of inventory.h solved by every planner of the library and
// every LP backend built in; exits 1 unless all of them converge and their
// values agree within the bounds their stopping rules guarantee.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "bellman/bellman.h"
#include "every_planner.h"
#include "inventory.h"

namespace {

double SupDistance(const std::vector<double>& a, const std::vector<double>& b) {
  double largest = 0.0;
  for (size_t s = 0; s < a.size(); ++s) {
    largest = std::max(largest, std::abs(a[s] - b[s]));
  }
  return largest;
}

int Run() {
  const bellman::Mdp mdp = inventory::Build(inventory::Settings{});
  bellman::PlanningOptions options;
  options.gamma = 0.95;
  options.tolerance = 1e-6;
  options.max_iterations = 100000;
  std::printf("inventory: %d states, %d actions, gamma %g, tolerance %g\n\n",
              mdp.num_states(), mdp.num_actions(), options.gamma,
              options.tolerance);

  const std::vector<examples::PlannerRun> runs =
      examples::RunEveryPlanner(mdp, options);
  bool consistent = true;
  for (const examples::PlannerRun& run : runs) {
    if (!run.result.summary.converged()) {
      std::printf("%s did not converge: %s\n", run.name.c_str(),
                  run.result.summary.message.c_str());
      consistent = false;
    }
  }
  if (!consistent) return 1;

  // Each V is within its bound of V*, so two of them are within the sum of
  // theirs. The residuals behind the bounds are themselves rounded: 1e-9 of
  // the values' size covers that (the rounding of a backup is about 1e-15 of
  // it, the bounds here about 1e-5 of the values).
  const examples::PlannerRun& reference = runs.front();
  double scale = 1.0;
  for (double v : reference.result.values) scale = std::max(scale, std::abs(v));
  std::printf("%-28s %10s %12s %12s %14s\n", "planner", "iterations",
              "|TV - V|", "bound", "max |V - V'|");
  for (const examples::PlannerRun& run : runs) {
    double farthest = 0.0;
    // A NaN bound would let every comparison below pass.
    bool within = std::isfinite(run.error_bound);
    if (!within) std::printf("%s claims no finite bound\n", run.name.c_str());
    for (const examples::PlannerRun& other : runs) {
      const double distance =
          SupDistance(run.result.values, other.result.values);
      farthest = std::max(farthest, distance);
      if (distance > run.error_bound + other.error_bound + 1e-9 * scale) {
        std::printf(
            "%s and %s differ by %.3g, more than their bounds %.3g + %.3g\n",
            run.name.c_str(), other.name.c_str(), distance, run.error_bound,
            other.error_bound);
        within = false;
      }
    }
    consistent = consistent && within;
    std::printf("%-28s %10d %12.3g %12.3g %14.3g\n", run.name.c_str(),
                run.result.summary.iterations,
                run.result.summary.bellman_residual, run.error_bound, farthest);
  }

  std::printf("\nstock  order  V*\n");
  for (int s = 0; s < mdp.num_states(); ++s) {
    std::printf("%5d  %5d  %.4f\n", s, reference.result.policy[s],
                reference.result.values[s]);
  }
  std::printf("\n%zu runs %s\n", runs.size(),
              consistent ? "agree within their bounds" : "DISAGREE");
  return consistent ? 0 : 1;
}

}  // namespace

int main() {
  try {
    return Run();
  } catch (const std::exception& error) {
    std::fprintf(stderr, "solve_inventory: %s\n", error.what());
    return 1;
  }
}
