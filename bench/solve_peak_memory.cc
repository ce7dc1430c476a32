// bellman_solve_rss [side=1024] [seed=1] [planner=value-iteration] [gamma=0.9]
//                   [tolerance=1e-3]
//
// Builds a random side x side lake (hole probability 0.1, course dynamics) and
// plans on it with the named planner of the registry (Planners(): any but the
// LP, which needs a backend), printing the peak resident set after each
// phase. Run it under /usr/bin/time -v for the whole-process peak; the
// per-phase lines say which phase sets it, since the peak only ever grows.

#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bellman/algorithms/planners.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/mdp.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

double PeakRssMegabytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

void Report(const char* phase, const Stopwatch& stopwatch) {
  std::fprintf(stderr, "%-8s peak RSS %8.1f MB  at %7.3f s\n", phase,
               PeakRssMegabytes(), stopwatch.Seconds());
}

int Run(int argc, char** argv) {
  const int side = argc > 1 ? std::atoi(argv[1]) : 1024;
  const uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const Planner& planner =
      FindPlanner(argc > 3 ? argv[3] : Planners().front().name);
  PlanningOptions options;
  if (argc > 4) options.gamma = std::strtod(argv[4], nullptr);
  if (argc > 5) options.tolerance = std::strtod(argv[5], nullptr);
  options.max_iterations = 1000000;

  const Stopwatch stopwatch;
  Report("start", stopwatch);
  const LakeMap map = RandomLakeMap(side, side, 0.1, seed);
  Report("map", stopwatch);
  const Mdp mdp = BuildFrozenLake(map);
  Report("model", stopwatch);
  const PlanningResult result = RunPlanner(planner, mdp, options);
  Report("solve", stopwatch);
  std::printf("%dx%d lake: %d states, %lld entries, rewards per %s; %s\n", side,
              side, mdp.num_states(), static_cast<long long>(mdp.num_entries()),
              mdp.rewards().by_next_state().empty() ? "entry" : "next state",
              result.summary.BriefReport().c_str());
  return result.summary.converged() ? 0 : 2;
}

}  // namespace
}  // namespace bellman

int main(int argc, char** argv) {
  try {
    return bellman::Run(argc, argv);
  } catch (const bellman::InvalidInput& error) {
    std::fprintf(stderr, "bellman_solve_rss: %s\n", error.what());
    return 1;
  }
}
