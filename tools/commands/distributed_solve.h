#ifndef BELLMAN_TOOLS_COMMANDS_DISTRIBUTED_SOLVE_H_
#define BELLMAN_TOOLS_COMMANDS_DISTRIBUTED_SOLVE_H_

#include <string>
#include <string_view>
#include <vector>

#include "bellman/algorithms/planners.h"
#include "bellman/algorithms/planning/planning.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/model_source.h"

namespace bellman {

// solve's --engine: in memory (one process), or the PETSc engine (the model's
// rows spread over the MPI ranks of mpirun, or one rank without it).
enum class SolveEngine { kMemory, kPetsc };
// "memory", "petsc"; throws InvalidInput listing them.
SolveEngine ParseSolveEngine(std::string_view name);
std::vector<std::string> SolveEngineNames();

// What `bellman solve --engine petsc` was asked.
struct DistributedSolve {
  std::vector<std::string> args;  // the command line, which every rank shares
  const ModelSourceOptions* source = nullptr;
  const Planner* planner = nullptr;
  PlanningOptions planning;
  OutputOptions output;
  bool quiet = false;
  std::string petsc_options;  // --petsc-options
};

// Runs it on every rank: rank 0 alone prints and writes; every rank returns
// the same exit code, and bad input reaches every rank (rank 0 says what).
// Throws InvalidInput, on every rank alike, for what the engine cannot run
// (another algorithm, a model that is not a lake, a build without PETSc).
int RunDistributedSolve(const DistributedSolve& request);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_COMMANDS_DISTRIBUTED_SOLVE_H_
