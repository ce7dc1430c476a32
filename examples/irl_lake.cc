// Inverse RL (Ng & Russell) on the course's FrozenLake 8x8: the reward R(s)
// that makes its optimal policy optimal, found on every LP backend built in.
// Exits 1 unless every backend solves the LP, the expert is optimal under the
// reward it returns, and the backends' optima agree (the LP's optimal point
// need not be unique, its optimal value is).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "bellman/bellman.h"

namespace {

int Run() {
  const bellman::Mdp lake =
      bellman::BuildFrozenLake(bellman::FrozenLake8x8Map());
  bellman::PlanningOptions planning;
  planning.algorithm = bellman::PlanningAlgorithm::kPolicyIteration;
  const bellman::PlanningResult expert = bellman::Plan(lake, planning);

  bellman::IrlOptions options;
  options.gamma = planning.gamma;
  bool ok = true;
  std::vector<bellman::IrlResult> results;
  for (const std::string& backend : bellman::AvailableLpBackends()) {
    bellman::IrlResult irl = bellman::SolveIrl(
        lake, expert.policy, options, *bellman::CreateLpSolver(backend));
    std::printf("%s: %s; |R|_1 %.4g, %d states with R != 0, expert %s\n",
                backend.c_str(), irl.summary.message.c_str(),
                irl.reward_l1_norm, irl.nonzeros,
                irl.expert_optimal ? "optimal" : "NOT optimal");
    ok = ok && irl.solved() && irl.expert_optimal;
    results.push_back(std::move(irl));
  }
  if (results.empty()) {
    std::printf("no LP backend built in: nothing to run\n");
    return 0;
  }
  if (!ok) return 1;

  // The backends stop within about 1e-7 (relative) of the optimum; 1e-6 of the
  // objective's size is a different answer, not rounding.
  const double objective = results.front().objective;
  for (const bellman::IrlResult& irl : results) {
    if (std::abs(irl.objective - objective) >
        1e-6 * std::max(1.0, std::abs(objective))) {
      std::printf("objectives differ: %s %.9g, %s %.9g\n",
                  results.front().lp_backend.c_str(), objective,
                  irl.lp_backend.c_str(), irl.objective);
      return 1;
    }
  }

  // Rounding of the LP's solution cleared, so that a zero prints as 0.
  const std::vector<double> reward =
      bellman::WithoutRoundOff(results.front().reward, options);
  const bellman::GridLayout& grid = *lake.grid();
  std::printf("\nR(s) from %s (objective %.6g)\n",
              results.front().lp_backend.c_str(), objective);
  for (int row = 0; row < grid.rows; ++row) {
    for (int col = 0; col < grid.cols; ++col) {
      std::printf(" %6.3f", reward[row * grid.cols + col]);
    }
    std::printf("\n");
  }
  return 0;
}

}  // namespace

int main() {
  try {
    return Run();
  } catch (const std::exception& error) {
    std::fprintf(stderr, "irl_lake: %s\n", error.what());
    return 1;
  }
}
