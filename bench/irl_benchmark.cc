// IRL and LP planning on random lakes, per backend and formulation:
//   build/bench/bellman_irl_bench --benchmark_filter=Irl/sparse
// Each benchmark is one whole solve (building the LP included), as `bellman
// irl` and `bellman solve --algorithm lp` run it.
#include <benchmark/benchmark.h>

#include <map>
#include <string>

#include "bellman/algorithms/lp/irl.h"
#include "bellman/algorithms/lp/lp_planning.h"
#include "bellman/algorithms/planning/planning.h"
#include "bellman/backends/lp_registry.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

// The lake of side n and the course pipeline's expert on it (value iteration at
// the course's defaults), built once per size.
struct Lake {
  Mdp mdp;
  DeterministicPolicy expert;
};

const Lake& CachedLake(int n) {
  static std::map<int, Lake> lakes;
  auto it = lakes.find(n);
  if (it == lakes.end()) {
    Mdp mdp = BuildFrozenLake(RandomLakeMap(n, n, 0.2, /*seed=*/1));
    DeterministicPolicy expert = Plan(mdp, PlanningOptions{}).policy;
    it = lakes.emplace(n, Lake{std::move(mdp), std::move(expert)}).first;
  }
  return it->second;
}

void Irl(benchmark::State& state, std::string backend,
         IrlFormulation formulation) {
  const Lake& lake = CachedLake(static_cast<int>(state.range(0)));
  const auto solver = CreateLpSolver(backend);
  IrlOptions options;
  options.formulation = formulation;
  for (auto _ : state) {
    const IrlResult result = SolveIrl(lake.mdp, lake.expert, options, *solver);
    if (!result.expert_optimal)
      state.SkipWithError("the expert is not optimal");
    benchmark::DoNotOptimize(result.objective);
  }
  state.counters["states"] = lake.mdp.num_states();
}

void LpPlanning(benchmark::State& state, std::string backend) {
  const Lake& lake = CachedLake(static_cast<int>(state.range(0)));
  const auto solver = CreateLpSolver(backend);
  for (auto _ : state) {
    const PlanningResult result = PlanByLinearProgram(lake.mdp, {}, *solver);
    if (!result.summary.converged()) state.SkipWithError("the LP failed");
    benchmark::DoNotOptimize(result.values.data());
  }
  state.counters["states"] = lake.mdp.num_states();
}

void RegisterAll() {
  for (const std::string& backend : AvailableLpBackends()) {
    benchmark::RegisterBenchmark(("Irl/sparse/" + backend).c_str(), Irl,
                                 backend, IrlFormulation::kSparse)
        ->Arg(8)
        ->Arg(16)
        ->Arg(32)
        ->Arg(64)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
    // Dense rows are (A - 1) S^2 entries: 50 million at 64x64, too many to
    // hold.
    benchmark::RegisterBenchmark(("Irl/dense/" + backend).c_str(), Irl, backend,
                                 IrlFormulation::kDense)
        ->Arg(8)
        ->Arg(16)
        ->Arg(32)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
    benchmark::RegisterBenchmark(("LpPlanning/" + backend).c_str(), LpPlanning,
                                 backend)
        ->Arg(8)
        ->Arg(16)
        ->Arg(32)
        ->Arg(64)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
  }
}

}  // namespace
}  // namespace bellman

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  bellman::RegisterAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
