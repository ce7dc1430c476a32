// LpSolver::Solve on small LPs built from the bytes, on every backend compiled
// in: costs, bounds and coefficients are drawn from magnitudes that have
// aborted a backend (CLP asserts on a cost of 1e25 and a bound of 1e100, GLPK
// on coefficients beyond 1e154 or below 1e-162), with infinities, NaN and
// denormals among them. Every input must end in InvalidInput or a result; an
// optimum must come with a solution of the problem's size.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bellman/backends/lp_problem.h"
#include "bellman/backends/lp_registry.h"
#include "bellman/backends/lp_solver.h"
#include "bellman/fuzz/fuzz_bytes.h"
#include "bellman/mdp/base/error.h"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr double kValues[] = {0,
                              1,
                              -1,
                              0.5,
                              3,
                              -7,
                              1e-300,
                              -1e-300,
                              1e-20,
                              1e-21,
                              1e20,
                              1e21,
                              1e25,
                              -1e25,
                              1e27,
                              1e30,
                              1e100,
                              -1e100,
                              1e150,
                              1e155,
                              1e-150,
                              1e-170,
                              1e300,
                              -1e300,
                              4.9e-324,
                              std::numeric_limits<double>::max(),
                              kInf,
                              -kInf,
                              std::numeric_limits<double>::quiet_NaN()};

using Bytes = bellman::fuzz::FuzzBytes;

// Two values, the smaller first. Held by value: std::minmax of two
// temporaries returns references to them, which die with the statement.
std::pair<double, double> OrderedPair(Bytes& bytes) {
  const double first = bytes.Value();
  const double second = bytes.Value();
  return {std::min(first, second), std::max(first, second)};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bellman;
  Bytes bytes(data, size, kValues);
  const int num_cols = 1 + bytes.Next() % 6;
  const int num_rows = bytes.Next() % 7;
  const uint8_t flags = bytes.Next();
  LpProblem lp(flags & 1 ? LpSense::kMaximize : LpSense::kMinimize);
  if (flags & 2) lp.set_objective_offset(bytes.Value());
  for (int j = 0; j < num_cols; ++j) {
    // Ordered, so that most inputs get past Validate to the backends.
    const auto [lower, upper] = OrderedPair(bytes);
    lp.AddColumn(lower, upper, bytes.Value());
  }
  std::vector<LpTerm> terms;
  for (int i = 0; i < num_rows; ++i) {
    const auto [lower, upper] = OrderedPair(bytes);
    terms.clear();
    for (int j = 0; j < num_cols; ++j) {
      const double value = bytes.Value();
      if (value != 0) terms.push_back({j, value});
    }
    lp.AddRow(lower, upper, terms);
  }
  LpOptions options;
  // A method drawn from all of them, with a limit that keeps every input
  // short. Each backend runs it only where it honours limits: the barrier
  // methods take none, CLP's calls abort() itself when its iterates diverge
  // ("primal off to infinity" in ClpPredictorCorrector::updateSolution), with
  // no hook to return through, and after GLPK's fails inside, the simplex that
  // settles the answer can run without end on such inputs.
  options.method =
      kLpMethods.entries[(flags >> 2) % kLpMethods.entries.size()].value;
  options.iteration_limit = 10000;
  for (const std::string& backend : AvailableLpBackends()) {
    const std::unique_ptr<LpSolver> solver = CreateLpSolver(backend);
    const LpMethodCapabilities can = solver->capabilities(options.method);
    if (!can.available || !can.honours_limits) continue;
    try {
      const LpResult result = solver->Solve(lp, options);
      const size_t num_duals =
          static_cast<size_t>(can.returns_duals ? num_rows : 0);
      if (result.optimal() &&
          (result.primal.size() != static_cast<size_t>(num_cols) ||
           result.dual.size() != num_duals)) {
        std::abort();
      }
    } catch (const InvalidInput&) {
    }
  }
  return 0;
}
