// The inventory world solved by policy iteration, with Bellman::planning
// alone: its headers one by one, as the umbrella header needs every library.
#include <cstdio>
#include <exception>

#include "bellman/algorithms/planning/planning.h"
#include "inventory.h"

int main() {
  try {
    const bellman::Mdp mdp = inventory::Build(inventory::Settings{});
    bellman::PlanningOptions options;
    options.algorithm = bellman::PlanningAlgorithm::kPolicyIteration;
    options.gamma = 0.95;
    const bellman::PlanningResult result = bellman::Plan(mdp, options);
    std::printf("%s\n", result.summary.BriefReport().c_str());
    std::printf("stock 0: order %d, V* %.4f\n", result.policy[0],
                result.values[0]);
    return result.summary.converged() ? 0 : 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "plan_inventory: %s\n", error.what());
    return 1;
  }
}
