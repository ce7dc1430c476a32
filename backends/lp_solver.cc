#include "backends/lp_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "mdp/error.h"
#include "mdp/strings.h"

namespace bellman {

const char* LpMethodName(LpMethod method) {
  switch (method) {
    case LpMethod::kAutomatic:
      return "automatic";
    case LpMethod::kPrimalSimplex:
      return "primal_simplex";
    case LpMethod::kDualSimplex:
      return "dual_simplex";
    case LpMethod::kBarrier:
      return "barrier";
  }
  return "unknown";
}

const char* LpStatusName(LpStatus status) {
  switch (status) {
    case LpStatus::kNotSolved:
      return "not_solved";
    case LpStatus::kOptimal:
      return "optimal";
    case LpStatus::kInfeasible:
      return "infeasible";
    case LpStatus::kUnbounded:
      return "unbounded";
    case LpStatus::kInfeasibleOrUnbounded:
      return "infeasible_or_unbounded";
    case LpStatus::kIterationLimit:
      return "iteration_limit";
    case LpStatus::kTimeLimit:
      return "time_limit";
    case LpStatus::kError:
      return "error";
  }
  return "unknown";
}

const char* LpCallStatusName(LpCallStatus status) {
  switch (status) {
    case LpCallStatus::kOk:
      return "ok";
    case LpCallStatus::kWarning:
      return "warning";
    case LpCallStatus::kError:
      return "error";
  }
  return "unknown";
}

bool LpOptions::IsValid(std::string* error) const {
  const auto fail = [error](std::string message) {
    if (error != nullptr) *error = std::move(message);
    return false;
  };
  // Written so that NaN fails every comparison and is rejected.
  if (!(primal_feasibility_tolerance > 0 && primal_feasibility_tolerance < 1)) {
    return fail(
        "LpOptions.primal_feasibility_tolerance must be in (0, 1), is " +
        FormatNumber(primal_feasibility_tolerance));
  }
  if (!(dual_feasibility_tolerance > 0 && dual_feasibility_tolerance < 1)) {
    return fail("LpOptions.dual_feasibility_tolerance must be in (0, 1), is " +
                FormatNumber(dual_feasibility_tolerance));
  }
  if (!(time_limit_seconds >= 0)) {
    return fail("LpOptions.time_limit_seconds must be >= 0, is " +
                FormatNumber(time_limit_seconds));
  }
  if (iteration_limit < 0) {
    return fail(StrFormat("LpOptions.iteration_limit must be >= 0, is %d",
                          iteration_limit));
  }
  return true;
}

std::string LpResult::BriefReport() const {
  std::string report = LpStatusName(status);
  if (status == LpStatus::kOptimal) {
    report += ", objective " + FormatNumber(objective);
  }
  report += StrFormat(", %d iterations, %.3g s", iterations, seconds);
  if (call_status != LpCallStatus::kOk) report += ": " + message;
  return report;
}

void ValidateLpInput(const LpProblem& problem, const LpOptions& options) {
  problem.Validate();
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
}

LpOutcome LpOutcome::Ok(LpStatus status, std::string message) {
  return {status, LpCallStatus::kOk, std::move(message)};
}

LpOutcome LpOutcome::Warning(LpStatus status, std::string message) {
  return {status, LpCallStatus::kWarning, std::move(message)};
}

LpOutcome LpOutcome::Error(std::string message) {
  return {LpStatus::kError, LpCallStatus::kError, std::move(message)};
}

LpResult LpSolver::Solve(const LpProblem& problem,
                         const LpOptions& options) const {
  const Stopwatch stopwatch;
  ValidateLpInput(problem, options);
  LpResult result;
  LpOutcome outcome;
  if (options.method == LpMethod::kBarrier &&
      (!std::isinf(options.time_limit_seconds) ||
       options.iteration_limit != std::numeric_limits<int>::max())) {
    // glp_interior takes neither limit, and CLP's initialSolve hands them only
    // to the crossover after the barrier: a limit would be silently exceeded.
    outcome =
        LpOutcome::Error(name() +
                         ": the barrier method supports neither a time limit "
                         "nor an iteration limit");
  } else {
    outcome = Run(problem, options, stopwatch, result);
  }
  if (outcome.status == LpStatus::kOptimal) {
    // A backend's "optimal" is checked, not trusted: a point that breaks a
    // bound by far more than the tolerance allows is a failure of the backend.
    double scale = 1.0;
    for (const double x : result.primal) scale = std::max(scale, std::abs(x));
    const double violation = problem.MaxBoundViolation(result.primal);
    const double allowed =
        kOptimumViolationFactor * options.primal_feasibility_tolerance * scale;
    if (!(violation <= allowed)) {
      outcome = LpOutcome::Error(StrFormat(
          "%s reported an optimum that violates a bound by %s (allowed %s): %s",
          name().c_str(), FormatNumber(violation).c_str(),
          FormatNumber(allowed).c_str(), outcome.message.c_str()));
      result.primal.clear();
      result.dual.clear();
      result.reduced_costs.clear();
      result.objective = std::numeric_limits<double>::quiet_NaN();
    }
  }
  result.status = outcome.status;
  result.call_status = outcome.call_status;
  result.message = std::move(outcome.message);
  result.seconds = stopwatch.Seconds();
  return result;
}

}  // namespace bellman
