#include "bellman/backends/lp_registry.h"

#include "bellman/backends/clp_solver.h"
#include "bellman/backends/glpk_solver.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

using LpSolverFactory = std::unique_ptr<LpSolver> (*)();

// The one list of backends, one line each, in the order AvailableLpBackends
// gives (the first is the default); each solver says its own name and
// capabilities. A backend whose library is optional is compiled only when its
// CMake option defines BELLMAN_HAVE_<NAME>. A plain table rather than
// self-registering objects: static initialisers in a static library are
// dropped by the linker when nothing references their file.
const std::vector<LpSolverFactory>& Factories() {
  static const std::vector<LpSolverFactory> factories = {
#ifdef BELLMAN_HAVE_GLPK
      &NewGlpkSolver,
#endif
#ifdef BELLMAN_HAVE_CLP
      &NewClpSolver,
#endif
  };
  return factories;
}

}  // namespace

std::vector<std::string> AvailableLpBackends() {
  std::vector<std::string> names;
  for (const LpSolverFactory factory : Factories()) {
    names.push_back(factory()->name());
  }
  return names;
}

std::string AvailableLpBackendList() {
  const std::string list = internal::JoinNames(AvailableLpBackends());
  return list.empty() ? "none (no LP backend compiled in)" : list;
}

std::unique_ptr<LpSolver> CreateLpSolver(const std::string& name) {
  for (const LpSolverFactory factory : Factories()) {
    std::unique_ptr<LpSolver> solver = factory();
    if (solver->name() == name) return solver;
  }
  throw InvalidInput("unknown LP backend '" + name +
                     "'; available: " + AvailableLpBackendList());
}

}  // namespace bellman
