// TD policy evaluation on the course's 8x8 lake and a random 64x64 lake, with
// 10^6 transitions of the uniform random policy: online TD(0) updates per
// second (tabular and polynomial features, from a replay buffer and from fresh
// uniform samples), fitted TD with Ceres, LSTD, and how long fitted TD takes
// to come within 1e-3 (sup norm) of LSTD on the same buffer.
// See bench/README.md for the numbers on our machine.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bellman/algorithms/learning/td.h"
#include "bellman/algorithms/learning/value_function.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

constexpr int64_t kTransitions = 1000000;
constexpr double kTarget = 1e-3;

// The model, its uniform policy, a buffer of 10^6 uniform-state transitions
// and LSTD's answer on it, built once per side (never freed: the process ends
// right after).
struct Setting {
  Mdp mdp;
  StochasticPolicy policy;
  ReplayBuffer buffer;
  TransitionTable table;
};

const Setting& CachedSetting(int n) {
  static auto* const cache = new std::map<int, std::unique_ptr<Setting>>();
  std::unique_ptr<Setting>& setting = (*cache)[n];
  if (!setting) {
    Mdp mdp = BuildFrozenLake(n == 8 ? FrozenLake8x8Map()
                                     : RandomLakeMap(n, n, 0.1, 1));
    StochasticPolicy policy(mdp.num_states(), mdp.num_actions());
    Rng rng(1);
    ReplayBuffer buffer = CollectSamples(
        mdp, policy, StateDistribution::kUniform, kTransitions, 1000, rng);
    TransitionTable table = TabulateTransitions(buffer.transitions());
    setting =
        std::make_unique<Setting>(Setting{std::move(mdp), std::move(policy),
                                          std::move(buffer), std::move(table)});
  }
  return *setting;
}

double SupDistance(const std::vector<double>& a, const std::vector<double>& b) {
  double largest = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    largest = std::max(largest, std::abs(a[i] - b[i]));
  }
  return largest;
}

// The benchmarks' second argument: 0 tabular, 1 poly:3.
const char* FeatureSpecOf(const benchmark::State& state) {
  return state.range(1) == 0 ? "tabular" : "poly:3";
}
AnyValueFunction FeaturesOf(const benchmark::State& state,
                            const Setting& setting) {
  return BuildValueFunction(ParseFeatureSpec(FeatureSpecOf(state)),
                            setting.mdp);
}

// 10^6 semi-gradient updates (B = 1) drawn from the buffer.
void BM_OnlineTdFromBuffer(benchmark::State& state) {
  const Setting& setting = CachedSetting(static_cast<int>(state.range(0)));
  const AnyValueFunction f = FeaturesOf(state, setting);
  OnlineTdOptions options;
  options.samples = kTransitions;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        RunOnlineTdOnBuffer(setting.mdp, setting.buffer, f, options));
  }
  state.SetItemsProcessed(state.iterations() * kTransitions);
  state.SetLabel(FeatureSpecOf(state));
}
BENCHMARK(BM_OnlineTdFromBuffer)
    ->ArgsProduct({{8, 64}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// The same with every transition sampled fresh: s uniform, a ~ pi, s' ~ P.
void BM_OnlineTdUniformSamples(benchmark::State& state) {
  const Setting& setting = CachedSetting(static_cast<int>(state.range(0)));
  const AnyValueFunction f =
      BuildValueFunction(ParseFeatureSpec("tabular"), setting.mdp);
  OnlineTdOptions options;
  options.samples = kTransitions;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        RunOnlineTd(setting.mdp, setting.policy, f, options));
  }
  state.SetItemsProcessed(state.iterations() * kTransitions);
}
BENCHMARK(BM_OnlineTdUniformSamples)
    ->Arg(8)
    ->Arg(64)
    ->Unit(benchmark::kMillisecond);

void BM_Lstd(benchmark::State& state) {
  const Setting& setting = CachedSetting(static_cast<int>(state.range(0)));
  const AnyValueFunction f = FeaturesOf(state, setting);
  for (auto _ : state) {
    benchmark::DoNotOptimize(RunLstd(setting.mdp, setting.table,
                                     std::get<LinearValueFunction>(f),
                                     LstdOptions()));
  }
  state.SetLabel(FeatureSpecOf(state));
}
BENCHMARK(BM_Lstd)
    ->ArgsProduct({{8, 64}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// Fitted TD (squared loss, default tolerance) on the tabulated buffer; the
// counter is its sup distance to LSTD.
void BM_FittedTd(benchmark::State& state) {
  const Setting& setting = CachedSetting(static_cast<int>(state.range(0)));
  const AnyValueFunction f = FeaturesOf(state, setting);
  const TdResult lstd =
      RunLstd(setting.mdp, setting.table, std::get<LinearValueFunction>(f),
              LstdOptions());
  TdResult fitted;
  for (auto _ : state) {
    fitted = RunFittedTd(setting.mdp, setting.table, f, FittedTdOptions());
  }
  state.counters["outer_steps"] = fitted.summary.iterations;
  state.counters["distance_to_lstd"] = SupDistance(fitted.values, lstd.values);
  state.counters["transitions_per_second"] = benchmark::Counter(
      static_cast<double>(kTransitions), benchmark::Counter::kIsRate);
  state.SetLabel(FeatureSpecOf(state));
}
BENCHMARK(BM_FittedTd)
    ->ArgsProduct({{8, 64}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Fitted TD's time to come within 1e-3 (sup norm over the states) of LSTD
// on the same buffer. A run capped at K outer steps (tolerance ~0, so only the
// cap or the stall rule stops it) is the first K steps of any longer run, so
// the smallest K that gets there is found by doubling K and then bisecting;
// the counters are that K and the CPU time of its run. Online TD has no such
// row: with steps ~ 1/n each tabular state needs ~ (sigma / (1 - gamma) /
// 1e-3)^2 ~ 2.5e7 visits for sigma ~ 0.5, 1.6e9 updates on the 8x8 lake.
void BM_FittedTdTimeToLstd(benchmark::State& state) {
  const Setting& setting = CachedSetting(static_cast<int>(state.range(0)));
  const AnyValueFunction f = FeaturesOf(state, setting);
  const TdResult lstd =
      RunLstd(setting.mdp, setting.table, std::get<LinearValueFunction>(f),
              LstdOptions());
  FittedTdOptions options;
  options.tolerance = std::numeric_limits<double>::min();
  struct Run {
    double cpu_seconds = 0.0;
    double distance = 0.0;
    int outer_steps = 0;
  };
  const auto run = [&](int cap) {
    options.max_outer_iterations = cap;
    const std::clock_t start = std::clock();
    const TdResult fitted = RunFittedTd(setting.mdp, setting.table, f, options);
    return Run{static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC,
               SupDistance(fitted.values, lstd.values),
               fitted.summary.iterations};
  };
  Run reached;
  for (auto _ : state) {
    int below = 0;  // the largest cap known not to reach 1e-3
    int cap = 1;
    for (reached = run(cap); reached.distance > kTarget; reached = run(cap)) {
      // The stall rule stopped it before the cap: more steps do not help.
      if (reached.outer_steps < cap) break;
      below = cap;
      cap *= 2;
    }
    while (reached.distance <= kTarget && cap - below > 1) {
      const int middle = below + (cap - below) / 2;
      const Run tried = run(middle);
      if (tried.distance <= kTarget) {
        reached = tried;
        cap = middle;
      } else {
        below = middle;
      }
    }
  }
  state.counters["outer_steps"] = reached.outer_steps;
  state.counters["cpu_seconds_to_1e-3"] = reached.cpu_seconds;
  state.counters["distance_to_lstd"] = reached.distance;
  state.SetLabel(FeatureSpecOf(state));
}
BENCHMARK(BM_FittedTdTimeToLstd)
    ->ArgsProduct({{8, 64}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace bellman

BENCHMARK_MAIN();
