// Pictures: a grid picture of values and the policy on lakes from the course's
// 8x8 to 1024x1024 (where the cells become one heat-map image), in PNG and
// SVG, and a plot of long curves like the report's learning curves. The
// model, values and policy are made once per side, so only drawing is timed.
// See bench/README.md for the numbers on our machine.

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/tools/drawing/picture.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

constexpr double kHoleProbability = 0.1;
constexpr uint64_t kSeed = 1;

// A lake and its value iteration answer, made once per side (never freed: the
// process ends right after).
struct Solved {
  Mdp mdp;
  PlanningResult plan;
};
const Solved& SolvedLake(int n) {
  static auto* const cache = new std::map<int, std::unique_ptr<Solved>>();
  std::unique_ptr<Solved>& solved = (*cache)[n];
  if (!solved) {
    Mdp mdp = BuildFrozenLake(RandomLakeMap(n, n, kHoleProbability, kSeed));
    PlanningResult plan = Plan(mdp, PlanningOptions{});
    solved = std::make_unique<Solved>(Solved{std::move(mdp), std::move(plan)});
  }
  return *solved;
}

// Argument 0: the side; argument 1: 0 for PNG, 1 for SVG.
void BM_GridPicture(benchmark::State& state) {
  const Solved& solved = SolvedLake(static_cast<int>(state.range(0)));
  const PictureFormat format =
      state.range(1) == 0 ? PictureFormat::kPng : PictureFormat::kSvg;
  GridPicture picture;
  picture.title = "V* and the optimal policy";
  picture.values = solved.plan.values;
  picture.policy = &solved.plan.policy;
  size_t bytes = 0;
  for (auto _ : state) {
    const std::string file = DrawGridPicture(solved.mdp, picture, format);
    bytes = file.size();
    benchmark::DoNotOptimize(file.data());
  }
  state.counters["file_bytes"] = static_cast<double>(bytes);
  state.SetLabel(format == PictureFormat::kPng ? "png" : "svg");
}
BENCHMARK(BM_GridPicture)
    ->ArgsProduct({{8, 64, 256, 1024}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// Four curves of 12000 points each, the size of the report's learning curves
// at the training defaults. Argument: 0 for PNG, 1 for SVG.
void BM_Curves(benchmark::State& state) {
  const PictureFormat format =
      state.range(0) == 0 ? PictureFormat::kPng : PictureFormat::kSvg;
  constexpr int kPoints = 12000;
  CurvePicture picture;
  picture.title = "Four learning curves";
  for (int k = 0; k < 4; ++k) {
    Curve curve{"curve " + std::to_string(k), {}, {}};
    for (int i = 0; i < kPoints; ++i) {
      curve.x.push_back(i);
      curve.y.push_back(-std::exp(-i / (1000.0 * (k + 1))) +
                        0.01 * std::sin(0.1 * i));
    }
    picture.curves.push_back(std::move(curve));
  }
  for (auto _ : state) {
    const std::string file = DrawCurves(picture, format);
    benchmark::DoNotOptimize(file.data());
  }
  state.SetLabel(format == PictureFormat::kPng ? "png" : "svg");
}
BENCHMARK(BM_Curves)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bellman

BENCHMARK_MAIN();
