// Policy gradient on FrozenLake: sampling episodes, each estimator on a batch,
// the exact gradient, and a whole training run of the 8x8 lake to within 5% of
// its finite-horizon optimum. See bench/README.md for the numbers.

#include <benchmark/benchmark.h>

#include <vector>

#include "bellman/algorithms/learning/policy_gradient.h"
#include "bellman/algorithms/planning/sampling.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/policy.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

constexpr int kHorizon = 100;

const Mdp& Lake8x8() {
  static const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  return mdp;
}

// Episodes of the uniform policy (H = 100; on the 8x8 lake most run the whole
// horizon): items are episodes, and steps are counted too.
void BM_SampleEpisode(benchmark::State& state) {
  const Mdp& mdp = Lake8x8();
  const StochasticPolicy policy(mdp.num_states(), mdp.num_actions());
  Rng rng(1);
  int64_t steps = 0;
  for (auto _ : state) {
    const Episode episode = SampleEpisode(mdp, policy, kHorizon, rng);
    steps += episode.length();
    benchmark::DoNotOptimize(episode.rewards.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["steps_per_second"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SampleEpisode);

// One estimator over 1000 pre-sampled episodes: items are episodes.
void BM_Estimator(benchmark::State& state) {
  const Mdp& mdp = Lake8x8();
  const StochasticPolicy policy(mdp.num_states(), mdp.num_actions());
  const GradientEstimator estimator =
      static_cast<GradientEstimator>(state.range(0));
  Rng rng(1);
  std::vector<Episode> episodes;
  for (int k = 0; k < 1000; ++k) {
    episodes.push_back(SampleEpisode(mdp, policy, kHorizon, rng));
  }
  const ExactPolicyGradient exact =
      ComputeExactPolicyGradient(mdp, policy, kHorizon);
  const Baseline baseline =
      Baseline::TimeValues(exact.values_t_s, mdp.num_states());
  for (auto _ : state) {
    const GradientEstimate estimate =
        EstimatePolicyGradient(mdp, policy, episodes, estimator, baseline);
    benchmark::DoNotOptimize(estimate.total_variance);
  }
  state.SetLabel(GradientEstimatorName(estimator));
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_Estimator)->DenseRange(0, 2);

// The exact J, V_t, d_t and gradient over H = 100.
void BM_ExactPolicyGradient(benchmark::State& state) {
  const Mdp& mdp = Lake8x8();
  const StochasticPolicy policy(mdp.num_states(), mdp.num_actions());
  for (auto _ : state) {
    const ExactPolicyGradient exact =
        ComputeExactPolicyGradient(mdp, policy, kHorizon);
    benchmark::DoNotOptimize(exact.objective);
  }
}
BENCHMARK(BM_ExactPolicyGradient);

// The default training (baseline estimator with the exact V_t, natural
// ascent, step limit 0.3, 40 episodes per step, 12000 steps) on the 8x8 lake
// for sampling seeds 1-10; the counters give the learned policy's gap to the
// optimum, which must be < 5%.
void BM_Train8x8(benchmark::State& state) {
  const Mdp& mdp = Lake8x8();
  PolicyGradientOptions options;
  options.horizon = kHorizon;
  options.exact_objective_every = 0;
  options.seed = static_cast<uint64_t>(state.range(0));
  const double optimum = ComputeFiniteHorizonOptimum(mdp, kHorizon).objective;
  double relative_gap = 0.0;
  for (auto _ : state) {
    const PolicyGradientResult result = TrainPolicyGradient(mdp, options);
    state.PauseTiming();
    const double learned =
        ComputeExactPolicyGradient(mdp, result.policy, kHorizon).objective;
    relative_gap = (optimum - learned) / optimum;
    state.ResumeTiming();
  }
  state.counters["relative_gap"] = relative_gap;
  state.counters["optimum"] = optimum;
}
BENCHMARK(BM_Train8x8)
    ->DenseRange(1, 10)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
}  // namespace bellman

BENCHMARK_MAIN();
