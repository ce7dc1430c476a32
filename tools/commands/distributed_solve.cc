#include "bellman/tools/commands/distributed_solve.h"

#include <cstdlib>
#include <iostream>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/name_table.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/json_fields.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/commands/solve_json.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/tools/process/progress.h"
#include "bellman/worlds/lake_sources.h"
#include "bellman/worlds/model_sources.h"

#ifdef BELLMAN_WITH_PETSC
#include "bellman/engine/petsc/distributed_model.h"
#include "bellman/engine/petsc/distributed_planning.h"
#include "bellman/engine/petsc/row_source.h"
#include "bellman/engine/petsc/runtime.h"
#endif

namespace bellman {
namespace {

constexpr auto kEngineNames = MakeNameTable<SolveEngine>(
    "engine",
    {{SolveEngine::kMemory, "memory"}, {SolveEngine::kPetsc, "petsc"}});

// The planners the PETSc engine runs.
constexpr PlanningAlgorithm kDistributedPlanners[] = {
    PlanningAlgorithm::kValueIteration,
    PlanningAlgorithm::kInexactPolicyIteration};

PlanningAlgorithm DistributedPlanner(const Planner& planner) {
  std::vector<std::string> names;
  for (const PlanningAlgorithm algorithm : kDistributedPlanners) {
    if (planner.name == std::string_view(PlanningAlgorithmName(algorithm))) {
      return algorithm;
    }
    names.push_back(PlanningAlgorithmName(algorithm));
  }
  throw InvalidInput(std::string("--engine petsc runs --algorithm ") +
                     JoinWith(names, "or") + ", not " + planner.name);
}

#ifdef BELLMAN_WITH_PETSC

// Every step that can meet bad input runs on every rank and ends in an
// agreement, so that an error on any rank is an error on all: rank 0 says
// it, once, and the others exit quietly, none left waiting in a collective
// call. Bad input is the same on every rank (the same command line, the
// same files), so the ranks meet it at the same step; what one rank alone
// can meet (memory running out) ends the whole job instead.
class Agreement {
 public:
  explicit Agreement(const petsc::Runtime& runtime) : runtime_(runtime) {}

  template <typename Step>
  void Run(Step&& step) const {
    std::string error;
    try {
      step();
    } catch (const ErrorReportedByRankZero&) {
      throw;
    } catch (const InvalidInput& e) {
      error = e.what();
    } catch (const std::bad_alloc&) {
      Abort("out of memory");
    } catch (const std::exception& e) {
      Abort(e.what());
    }
    Fail(runtime_.FirstError(error));
  }

  // Ends the run on every rank with `message` (nothing when empty): every
  // rank must call it alike. Rank 0 prints it as the shell prints an error,
  // and the others wait until it has: mpirun ends the whole job once any rank
  // exits with an error, which could otherwise cut rank 0 short.
  void Fail(const std::string& message) const {
    if (message.empty()) return;
    if (runtime_.rank() == 0) {
      std::cerr << "bellman solve: error: " << message << "\n";
    }
    runtime_.Barrier();
    throw ErrorReportedByRankZero();
  }

 private:
  [[noreturn]] void Abort(const std::string& message) const {
    std::cerr << internal::StrFormat("bellman solve: error: rank %d: %s\n",
                                     runtime_.rank(), message.c_str());
    runtime_.Abort(kExitError);
  }

  const petsc::Runtime& runtime_;
};

// The command line and PETSC_OPTIONS, which must be the same on every rank.
std::string SharedSettings(const std::vector<std::string>& args) {
  std::string text;
  for (const std::string& arg : args) text += arg + '\0';
  const char* environment = std::getenv("PETSC_OPTIONS");
  return text + "PETSC_OPTIONS=" + (environment ? environment : "");
}

std::string UnusedOptionsError(const petsc::Runtime& runtime,
                               const Planner& planner) {
  const std::vector<std::string> unused = runtime.UnusedOptions();
  if (unused.empty()) return {};
  return "PETSc option " + unused.front() +
         " (--petsc-options or PETSC_OPTIONS) was read by nothing: unknown, "
         "or for a solver that --algorithm " +
         planner.name + " does not use";
}

int Solve(const DistributedSolve& request, PlanningAlgorithm algorithm) {
  const petsc::Runtime runtime(request.petsc_options);
  const Agreement agreement(runtime);
  const bool root = runtime.rank() == 0;
  const int disagreeing =
      runtime.FirstDisagreeingRank(SharedSettings(request.args));
  if (disagreeing >= 0) {
    agreement.Fail(internal::StrFormat(
        "rank %d was given another command line (or PETSC_OPTIONS) than "
        "rank 0: every rank must run the same bellman solve",
        disagreeing));
  }
  const Planner& planner = *request.planner;
  OutputFiles outputs;
  agreement.Run([&] {
    if (root) outputs.Add("--output", request.output.output);
  });

  ProgressLine progress(request.quiet || !root);
  progress.Show("building the model...");
  const Stopwatch build;
  const ModelSourceOptions& source = *request.source;
  LakeMap map;
  petsc::LocalRows rows;
  int64_t num_states = 0;
  agreement.Run([&] {
    map = LoadLakeMap(source);
    const petsc::RowSource rows_of =
        petsc::LakeRowSource(map, LakeDynamicsFrom(source.values));
    num_states = rows_of.num_states;
    rows = rows_of.rows(
        petsc::OwnedStates(num_states, runtime.rank(), runtime.size()));
  });
  // The ranks other than 0 need no map: rank 0 writes it in the JSON.
  if (!root) map = LakeMap();
  std::optional<petsc::DistributedModel> model;
  agreement.Run([&] { model.emplace(std::move(rows), num_states); });
  const double build_seconds = build.Seconds();

  PlanningOptions planning = request.planning;
  planning.algorithm = algorithm;
  progress.Show(std::string(planner.name) + "...");
  if (root && progress.shown()) {
    planning.on_iteration = [&](int iteration, double change) {
      progress.Update(planner.name, iteration, 0.0, planner.iteration_unit,
                      internal::StrFormat("change %.3g", change));
    };
  }
  std::optional<petsc::DistributedResult> result;
  agreement.Run([&] {
    result = petsc::PlanDistributed(*model, planning, [&] {
      agreement.Run([&] {
        const std::string error = UnusedOptionsError(runtime, planner);
        if (!error.empty()) throw InvalidInput(error);
      });
    });
  });
  const Summary& summary = result->summary;
  if (!summary.answered()) {
    agreement.Fail(summary.algorithm + " " + summary.message);
  }
  progress.Clear();

  const bool json = request.output.format == "json";
  std::vector<double> values;
  std::vector<int> policy;
  if (json) {
    values = petsc::GatherValues(result->values.get());
    policy = petsc::GatherPolicy(result->local_policy);
  }
  result->values.Reset();
  model.reset();
  agreement.Run([&] {
    if (!root) return;
    const std::string name =
        ChosenSource(source.values).model_name(source.values);
    if (json) {
      const GridLayout grid = LakeGridLayout(map);
      nlohmann::json fields = SolveJsonHeader(
          ModelJson(name, static_cast<int>(num_states),
                    std::vector<std::string>(kLakeActionNames.begin(),
                                             kLakeActionNames.end()),
                    &grid),
          build_seconds, planner, planning, summary, request.output.timings);
      fields["engine"] = "petsc";
      fields["ranks"] = runtime.size();
      fields["policy"] = std::move(policy);
      fields["values"] = std::move(values);
      outputs.Set("--output", fields.dump(2) + "\n");
    } else {
      outputs.Set(
          "--output",
          internal::StrFormat(
              "%s: %lld states, %d actions, gamma %s, %s on %d rank%s\n\n",
              name.c_str(), static_cast<long long>(num_states), kNumLakeActions,
              internal::FormatNumber(planning.gamma).c_str(),
              summary.algorithm.c_str(), runtime.size(),
              runtime.size() == 1 ? "" : "s") +
              summary.BriefReport() +
              internal::StrFormat("; model built in %.3g s\n", build_seconds) +
              "(--format json gives the values and the policy)\n");
    }
    outputs.Write();
  });
  if (!summary.converged()) {
    if (root) {
      std::cerr << "bellman: warning: " << summary.algorithm << " "
                << summary.message << "\n";
    }
    // Exit code 3 ends the job under mpirun: the warning must be out first.
    runtime.Barrier();
    return kExitNotConverged;
  }
  return kExitOk;
}

#endif  // BELLMAN_WITH_PETSC

}  // namespace

SolveEngine ParseSolveEngine(std::string_view name) {
  return kEngineNames.Parse(name);
}

std::vector<std::string> SolveEngineNames() { return kEngineNames.Names(); }

int RunDistributedSolve(const DistributedSolve& request) {
  const PlanningAlgorithm algorithm = DistributedPlanner(*request.planner);
  if (!ChosenSource(request.source->values).lake_map) {
    throw InvalidInput(
        "--engine petsc builds lakes (--world, --map or --random-size), "
        "each rank its own rows; not " +
        ChosenSource(request.source->values).Option() + " models");
  }
  if (!(request.planning.gamma < 1.0)) {
    throw InvalidInput("--engine petsc needs --gamma < 1");
  }
#ifdef BELLMAN_WITH_PETSC
  return Solve(request, algorithm);
#else
  static_cast<void>(algorithm);
  throw InvalidInput(
      "--engine petsc: this bellman was built without PETSc (configure with "
      "-DBELLMAN_WITH_PETSC=ON where petsc-dev is installed)");
#endif
}

}  // namespace bellman
