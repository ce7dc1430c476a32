#include "bellman/backends/lp_registry.h"

#include "bellman/mdp/base/error.h"

#ifdef BELLMAN_HAVE_GLPK
#include "bellman/backends/glpk_solver.h"
#endif
#ifdef BELLMAN_HAVE_CLP
#include "bellman/backends/clp_solver.h"
#endif

namespace bellman {
namespace {

struct Backend {
  const char* name;
  std::unique_ptr<LpSolver> (*create)();
};

// A plain table rather than self-registering objects: static initialisers in a
// static library are dropped by the linker when nothing references their file.
const std::vector<Backend>& Backends() {
  static const std::vector<Backend> backends = {
#ifdef BELLMAN_HAVE_GLPK
      {"glpk", &NewGlpkSolver},
#endif
#ifdef BELLMAN_HAVE_CLP
      {"clp", &NewClpSolver},
#endif
  };
  return backends;
}

}  // namespace

std::vector<std::string> AvailableLpBackends() {
  std::vector<std::string> names;
  for (const Backend& backend : Backends()) names.emplace_back(backend.name);
  return names;
}

std::unique_ptr<LpSolver> CreateLpSolver(const std::string& name) {
  for (const Backend& backend : Backends()) {
    if (name == backend.name) return backend.create();
  }
  std::string available;
  for (const Backend& backend : Backends()) {
    if (!available.empty()) available += ", ";
    available += backend.name;
  }
  if (available.empty()) available = "none (built without GLPK and CLP)";
  throw InvalidInput("unknown LP backend '" + name +
                     "'; available: " + available);
}

}  // namespace bellman
