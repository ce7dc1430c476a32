// bellman_planner_race [options] side...
//
// Every planner of the registry (Planners()) and the hand-written loops of
// hand_loops.h on the same random lake (RandomLakeMap(side, side, 0.1, seed
// 1), course dynamics), all to the same stopping rule, timed in one process;
// prints each one's time and its ratio to the hand 2-thread Jacobi loop's.
// Options:
//   --gamma G          discount (0.99)
//   --tolerance T      Bellman's --tolerance, and the hand loops' sweep change
//                      to stop at (1e-10: a certified ||V - V*|| <= 1e-8)
//   --epsilon E        Bellman's --epsilon (0: off): planners may stop once
//                      their certified bound is at most E; the answers are
//                      then held to max(E, tolerance / (1 - gamma))
//   --threads N        threads of Bellman's planners (0: every core)
//   --repetitions R    runs of each method; the best time is kept (1)
//   --time-limit S     a planner still running after S seconds is stopped
//                      and shown as such (600)
//   --planners A,B     only these planners of the registry (default: all);
//                      the hand 2-thread Jacobi loop always runs, for the
//                      ratios
//   --per-sweep K      instead: K sweeps of value iteration on one thread,
//                      Bellman's (timed between its on_iteration calls) beside
//                      the hand loop's, per sweep
//   --layout K         instead: K sweeps of each hand kernel (Jacobi,
//                      Gauss-Seidel, greedy step) at 1 and 2 threads over the
//                      model's action-major arrays and a state-major copy
// See bench/README.md for the tables and scripts/bench_planners.sh.

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "bellman/algorithms/planners.h"
#include "bellman/algorithms/planning/threads.h"
#include "bellman/bench/hand_loops.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman::bench {
namespace {

struct RaceOptions {
  double gamma = 0.99;
  double tolerance = 1e-10;
  double epsilon = 0.0;
  int threads = 0;
  int repetitions = 1;
  double time_limit = 600.0;
  int per_sweep = 0;
  int layout = 0;
  std::vector<std::string> planners;  // empty: every planner
  std::vector<int> sides;
};

// What a row of the table shows.
struct Run {
  std::string method;
  int threads = 0;
  int iterations = 0;
  double seconds = std::numeric_limits<double>::infinity();
  // CPU time of the whole process (every thread) in the run of best `seconds`:
  // on a loaded machine wall time counts the waits for a core, CPU time not.
  double cpu_seconds = 0.0;
  std::vector<double> values;
  std::string note;  // why there is no answer, or why it is not converged
};

double ProcessCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec +
                                    usage.ru_stime.tv_usec);
}

std::string LoadAverage() {
  std::ifstream file("/proc/loadavg");
  std::string one, five, fifteen;
  file >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

// ||T v - v||_inf by the hand greedy loop: the certificate every row is held
// to, computed the same way for all (bound = residual / (1 - gamma)).
double Residual(const HandCsr& model, const std::vector<double>& v,
                double gamma) {
  std::vector<int32_t> policy(model.num_states);
  return GreedySweep(model, v.data(), gamma, policy.data(), 2);
}

double SupDistance(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::quiet_NaN();
  double distance = 0.0;
  for (size_t s = 0; s < a.size(); ++s) {
    distance = std::max(distance, std::abs(a[s] - b[s]));
  }
  return distance;
}

template <typename Solve>
Run HandRun(const char* method, int threads, int repetitions, Solve solve) {
  Run run;
  run.method = method;
  run.threads = threads;
  for (int repetition = 0; repetition < repetitions; ++repetition) {
    const double cpu_start = ProcessCpuSeconds();
    HandSolve solved = solve(threads);
    if (solved.seconds < run.seconds) {
      run.seconds = solved.seconds;
      run.cpu_seconds = ProcessCpuSeconds() - cpu_start;
    }
    run.iterations = solved.sweeps;
    run.values = std::move(solved.values);
  }
  return run;
}

// Thrown from on_iteration to stop a planner past its time limit.
struct OutOfTime {};

Run PlannerRun(const Planner& planner, const Mdp& mdp,
               const RaceOptions& race) {
  Run run;
  run.method = planner.name;
  run.threads = ThreadCount(race.threads);
  if (planner.needs_lp_solver) {
    run.note = "skipped: an LP over every state (see irl_benchmark.cc)";
    return run;
  }
  if (planner.criterion != PlanningCriterion::kDiscounted) {
    run.note = "skipped: another criterion than V*";
    return run;
  }
  for (int repetition = 0; repetition < race.repetitions; ++repetition) {
    PlanningOptions options;
    options.gamma = race.gamma;
    options.tolerance = race.tolerance;
    options.epsilon = race.epsilon;
    options.max_iterations = std::numeric_limits<int>::max() / 2;
    options.threads = race.threads;
    const Stopwatch stopwatch;
    const double cpu_start = ProcessCpuSeconds();
    int iterations = 0;
    options.on_iteration = [&](int iteration, double) {
      iterations = iteration;
      if (stopwatch.Seconds() > race.time_limit) throw OutOfTime{};
    };
    try {
      PlanningResult result = RunPlanner(planner, mdp, options);
      const double seconds = stopwatch.Seconds();
      if (seconds < run.seconds) {
        run.seconds = seconds;
        run.cpu_seconds = ProcessCpuSeconds() - cpu_start;
      }
      run.iterations = result.summary.iterations;
      run.values = std::move(result.values);
      run.note = result.summary.converged() ? "" : result.summary.message;
    } catch (const OutOfTime&) {
      run.iterations = iterations;
      run.note = "stopped at the time limit";
      return run;
    }
  }
  return run;
}

// Prints a row; false if the run claims convergence but its values miss the
// certificate: the last sweep changed V by less than `tolerance`, so its
// Bellman residual is below gamma * tolerance (for Gauss-Seidel too: each
// state's update read values from this sweep or the last), and modified
// policy iteration stops on a residual below `tolerance`; so ||V - V*|| <=
// epsilon = tolerance / (1 - gamma), and two answers lie within 2 epsilon. A
// planner given --epsilon may stop once its own bound is at most that: the
// caller passes the larger of the two.
bool PrintRow(const Run& run, const HandCsr& model, double gamma,
              double epsilon, const Run& yardstick) {
  if (run.values.empty()) {
    std::printf("%-28s %7d %10d %10s %10s %10s %10s %10s %7s  %s\n",
                run.method.c_str(), run.threads, run.iterations, "-", "-", "-",
                "-", "-", "-", run.note.c_str());
    return true;
  }
  const double bound = Residual(model, run.values, gamma) / (1.0 - gamma);
  const double distance = SupDistance(run.values, yardstick.values);
  const bool certified =
      !run.note.empty() || (bound <= epsilon && distance <= 2.0 * epsilon);
  std::printf("%-28s %7d %10d %10.3f %10.3f %10.3f %10.2e %10.2e %7.2f  %s%s\n",
              run.method.c_str(), run.threads, run.iterations, run.seconds,
              run.cpu_seconds, 1e3 * run.seconds / std::max(run.iterations, 1),
              bound, distance, run.seconds / yardstick.seconds,
              run.note.c_str(), certified ? "" : "MISSES ITS CERTIFICATE");
  return certified;
}

// Runs every method and prints the table; false if an answer that claims
// convergence misses the certificate its stopping rule promises.
bool Race(const Mdp& mdp, const RaceOptions& race) {
  const HandCsr model = ActionMajor(mdp);
  const int kMaxSweeps = std::numeric_limits<int>::max() / 2;
  const auto jacobi = [&](int threads) {
    return SolveByJacobi(model, race.gamma, race.tolerance, kMaxSweeps,
                         threads);
  };
  const auto gauss_seidel = [&](int threads) {
    return SolveByGaussSeidel(model, race.gamma, race.tolerance, kMaxSweeps,
                              threads);
  };
  // OpenMP starts its threads at the first parallel region: not in a timing.
  {
    std::vector<double> v(model.num_states, 0.0), next(model.num_states);
    JacobiSweep(model, v.data(), next.data(), race.gamma, 2);
  }
  std::vector<Run> runs;
  runs.push_back(HandRun("hand jacobi", 2, race.repetitions, jacobi));
  const bool every_planner = race.planners.empty();
  if (every_planner) {
    runs.push_back(HandRun("hand jacobi", 1, race.repetitions, jacobi));
    runs.push_back(
        HandRun("hand gauss-seidel", 1, race.repetitions, gauss_seidel));
    runs.push_back(HandRun("hand gauss-seidel (blocks)", 2, race.repetitions,
                           gauss_seidel));
  }
  for (const Planner& planner : Planners()) {
    if (every_planner || std::find(race.planners.begin(), race.planners.end(),
                                   planner.name) != race.planners.end()) {
      runs.push_back(PlannerRun(planner, mdp, race));
    }
  }
  std::printf("%-28s %7s %10s %10s %10s %10s %10s %10s %7s\n", "method",
              "threads", "iterations", "seconds", "cpu s", "ms/iter", "bound",
              "|V-V_J2|", "ratio");
  const double epsilon =
      std::max(race.epsilon, race.tolerance / (1.0 - race.gamma));
  bool certified = true;
  for (const Run& run : runs) {
    certified &= PrintRow(run, model, race.gamma, epsilon, runs.front());
  }
  return certified;
}

// Per-sweep cost of Bellman's value iteration on one thread, from the times
// between its on_iteration calls (so neither its allocations nor its final
// greedy pass count), beside the hand Jacobi loop's over the same arrays and
// over a state-major copy. Best and median of `sweeps` sweeps, in the calling
// thread's CPU time, which a loaded machine's waits for a core do not inflate.
void PerSweep(const Mdp& mdp, const RaceOptions& race) {
  const auto summarize = [](const char* what, std::vector<double> seconds) {
    std::sort(seconds.begin(), seconds.end());
    std::printf("%-34s best %8.3f ms  median %8.3f ms\n", what,
                1e3 * seconds.front(), 1e3 * seconds[seconds.size() / 2]);
    return seconds.front();
  };
  std::vector<double> intervals;
  PlanningOptions options;
  options.gamma = race.gamma;
  options.tolerance = std::numeric_limits<double>::min();
  options.max_iterations = race.per_sweep;
  options.threads = 1;
  double last = 0.0;
  options.on_iteration = [&](int iteration, double) {
    const double now = ThreadCpuSeconds();
    if (iteration > 1) intervals.push_back(now - last);
    last = now;
  };
  Plan(mdp, options);
  const double library =
      summarize("bellman value-iteration, 1 thread", std::move(intervals));
  const auto hand = [&](const HandCsr& model) {
    std::vector<double> v(model.num_states, 0.0), next(model.num_states, 0.0);
    std::vector<double> seconds;
    for (int sweep = 0; sweep < race.per_sweep; ++sweep) {
      const double start = ThreadCpuSeconds();
      JacobiSweep(model, v.data(), next.data(), race.gamma, 1);
      seconds.push_back(ThreadCpuSeconds() - start);
      v.swap(next);
    }
    return seconds;
  };
  const double action_major =
      summarize("hand jacobi, 1 thread", hand(ActionMajor(mdp)));
  const StateMajorCopy copy(mdp);
  summarize("hand jacobi state-major, 1 thread", hand(copy.View()));
  std::printf("bellman / hand (best): %.2f\n", library / action_major);
}

// The layout question: each hand kernel over both layouts at 1 and 2
// threads, `race.layout` sweeps each, the layouts alternating sweep by sweep
// so that both see the same machine. A sweep's time is its slowest thread's
// CPU time in its block (so the waits of a loaded machine for a core count
// out); best and median.
void Layouts(const Mdp& mdp, const RaceOptions& race) {
  const StateMajorCopy copy(mdp);
  const HandCsr layouts[2] = {ActionMajor(mdp), copy.View()};
  const int S = mdp.num_states();
  std::vector<double> start(S, 0.0), scratch(S, 0.0);
  std::vector<int32_t> policy(S);
  for (int sweep = 0; sweep < 20; ++sweep) {
    JacobiSweep(layouts[0], start.data(), scratch.data(), race.gamma, 2);
    start.swap(scratch);
  }
  const char* kKernels[] = {"jacobi", "gauss-seidel", "greedy"};
  std::printf("%-14s %7s %22s %22s %8s\n", "kernel", "threads",
              "action-major best/med", "state-major best/med", "ratio");
  for (int kernel = 0; kernel < 3; ++kernel) {
    for (const int threads : {1, 2}) {
      std::vector<double> seconds[2];
      std::vector<double> v[2] = {start, start};
      for (int sweep = 0; sweep < race.layout; ++sweep) {
        for (int layout = 0; layout < 2; ++layout) {
          double thread_seconds[2] = {0.0, 0.0};
          const HandCsr& model = layouts[layout];
          if (kernel == 0) {
            JacobiSweep(model, v[layout].data(), scratch.data(), race.gamma,
                        threads, thread_seconds);
            v[layout].swap(scratch);
          } else if (kernel == 1) {
            GaussSeidelSweep(model, v[layout].data(), race.gamma, threads,
                             thread_seconds);
          } else {
            GreedySweep(model, v[layout].data(), race.gamma, policy.data(),
                        threads, thread_seconds);
          }
          seconds[layout].push_back(
              std::max(thread_seconds[0], thread_seconds[1]));
        }
      }
      double best[2], median[2];
      for (int layout = 0; layout < 2; ++layout) {
        std::sort(seconds[layout].begin(), seconds[layout].end());
        best[layout] = 1e3 * seconds[layout].front();
        median[layout] = 1e3 * seconds[layout][seconds[layout].size() / 2];
      }
      std::printf("%-14s %7d %10.3f /%8.3f ms %10.3f /%8.3f ms %8.2f\n",
                  kKernels[kernel], threads, best[0], median[0], best[1],
                  median[1], best[0] / best[1]);
    }
  }
}

int ParseInt(const char* text, const char* what) {
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (*end != '\0' || value < 0 || value > 1 << 20) {
    throw InvalidInput(std::string(what) + ": not a count: " + text);
  }
  return static_cast<int>(value);
}

double ParseDouble(const char* text, const char* what) {
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (*end != '\0' || !(value >= 0.0)) {
    throw InvalidInput(std::string(what) + ": not a number >= 0: " + text);
  }
  return value;
}

RaceOptions ParseOptions(int argc, char** argv) {
  RaceOptions race;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag.rfind("--", 0) == 0) {
      if (i + 1 == argc) throw InvalidInput(flag + ": needs a value");
      const char* value = argv[++i];
      if (flag == "--gamma") {
        race.gamma = ParseDouble(value, "--gamma");
      } else if (flag == "--tolerance") {
        race.tolerance = ParseDouble(value, "--tolerance");
      } else if (flag == "--epsilon") {
        race.epsilon = ParseDouble(value, "--epsilon");
      } else if (flag == "--threads") {
        race.threads = ParseInt(value, "--threads");
      } else if (flag == "--repetitions") {
        race.repetitions = std::max(1, ParseInt(value, "--repetitions"));
      } else if (flag == "--time-limit") {
        race.time_limit = ParseDouble(value, "--time-limit");
      } else if (flag == "--layout") {
        race.layout = ParseInt(value, "--layout");
      } else if (flag == "--planners") {
        std::stringstream names(value);
        for (std::string name; std::getline(names, name, ',');) {
          race.planners.push_back(FindPlanner(name).name);
        }
      } else if (flag == "--per-sweep") {
        race.per_sweep = ParseInt(value, "--per-sweep");
      } else {
        throw InvalidInput("unknown option " + flag);
      }
    } else {
      race.sides.push_back(ParseInt(argv[i], "side"));
    }
  }
  if (race.sides.empty()) throw InvalidInput("no lake side given");
  if (!(race.gamma < 1.0)) throw InvalidInput("--gamma must be below 1");
  return race;
}

int Main(int argc, char** argv) {
  const RaceOptions race = ParseOptions(argc, argv);
  int status = 0;
  for (const int side : race.sides) {
    const Mdp mdp = BuildFrozenLake(RandomLakeMap(side, side, 0.1, 1));
    std::printf(
        "\n%dx%d lake: %d states, %lld entries; gamma %g, tolerance %g; "
        "load average %s\n",
        side, side, mdp.num_states(), static_cast<long long>(mdp.num_entries()),
        race.gamma, race.tolerance, LoadAverage().c_str());
    if (race.layout > 0) {
      Layouts(mdp, race);
    } else if (race.per_sweep > 1) {
      PerSweep(mdp, race);
    } else if (!Race(mdp, race)) {
      status = 2;
    }
    std::printf("load average after: %s\n", LoadAverage().c_str());
    std::fflush(stdout);
  }
  return status;
}

}  // namespace
}  // namespace bellman::bench

int main(int argc, char** argv) {
  try {
    return bellman::bench::Main(argc, argv);
  } catch (const bellman::InvalidInput& error) {
    std::fprintf(stderr, "bellman_planner_race: %s\n", error.what());
    return 1;
  }
}
