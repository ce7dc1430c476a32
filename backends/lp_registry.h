#ifndef BELLMAN_BACKENDS_LP_REGISTRY_H_
#define BELLMAN_BACKENDS_LP_REGISTRY_H_

#include <memory>
#include <string>
#include <vector>

#include "bellman/backends/lp_solver.h"

namespace bellman {

// The names of the LP backends compiled into this build, in the registry's
// order (lp_registry.cc); the first is the default. Empty when the library was
// built with none.
std::vector<std::string> AvailableLpBackends();

// Those names joined by ", " as messages list them ("glpk, clp"), or
// "none (no LP backend compiled in)".
std::string AvailableLpBackendList();

// A new solver for the backend called name. Throws InvalidInput for a name that
// is unknown or not compiled in, listing the available ones:
//   unknown LP backend 'foo'; available: glpk, clp
std::unique_ptr<LpSolver> CreateLpSolver(const std::string& name);

}  // namespace bellman

#endif  // BELLMAN_BACKENDS_LP_REGISTRY_H_
