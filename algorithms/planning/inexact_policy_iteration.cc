#include "bellman/algorithms/planning/inexact_policy_iteration.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/algorithms/planning/sweeps.h"
#include "bellman/algorithms/planning/threads.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman::internal {
PlanningResult InexactPolicyIteration(const Mdp& mdp,
                                      const PlanningOptions& options) {
  const Stopwatch stopwatch;
  const CsrView model(mdp);
  const int S = model.num_states;
  const double gamma = options.gamma;
  const int threads = ThreadCount(options.threads);
  // The residual below which step 2 stops.
  // With epsilon the certificate replaces the course's tolerance.
  const double threshold = options.epsilon > 0.0 && gamma < 1.0
                               ? options.epsilon * (1.0 - gamma)
                               : options.tolerance;
  // A kept action may trail the best by the margin, which the residual (of
  // the true maximum) then shows: a margin below the threshold lets the run
  // stop once the policy is optimal.
  const double margin =
      std::min(options.tie_tolerance, kInexactMarginFraction * threshold);
  DeterministicPolicy policy = options.initial_policy;
  if (policy.empty()) policy = FirstAvailableActions(mdp);
  DeterministicPolicy evaluated;  // the policy whose values v approximates
  std::vector<double> v(S, 0.0);
  PolicyKrylovSolver solver(mdp, gamma, options.threads);
  PlanningResult result;
  Summary& summary = result.summary;
  summary.termination = Termination::kIterationLimit;
  long long krylov_iterations = 0;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    double residual =
        GreedySweep(model, v.data(), gamma, margin, /*keep_current=*/true,
                    threads, policy.data(), /*chosen_values=*/nullptr)
            .residual;
    if (!std::isfinite(residual) && iteration > 1) {
      // BiCGSTAB's iterates can overshoot past the largest double (or so near
      // it that T V does) where the values come near it. Sparse LU has no
      // iterates to overshoot: values it cannot give finitely do not fit a
      // double.
      EvaluationResult exact = EvaluatePolicyExact(mdp, evaluated, gamma);
      if (exact.summary.answered()) {
        v = std::move(exact.values);
        policy = evaluated;
        residual =
            GreedySweep(model, v.data(), gamma, margin, /*keep_current=*/true,
                        threads, policy.data(), /*chosen_values=*/nullptr)
                .residual;
      }
    }
    summary.iterations = iteration;
    summary.last_change = residual;
    summary.change_history.push_back(residual);
    if (options.on_iteration) options.on_iteration(iteration, residual);
    if (!std::isfinite(residual)) {
      summary.termination = Termination::kDiverged;
      break;
    }
    // The rounding term needs a pass over v: only once the rest passes.
    const bool converged =
        options.epsilon > 0.0
            ? residual / (1.0 - gamma) <= options.epsilon &&
                  CertifiedValueBound(mdp, v, gamma, residual) <=
                      options.epsilon
            : residual < options.tolerance;
    if (converged) {
      summary.termination = Termination::kConverged;
      result.policy = policy;
      break;
    }
    // On the last step the evaluation's values go unmeasured by a greedy
    // step; FinishPlanning measures them.
    evaluated = policy;
    const double target =
        std::max(kInexactForcing * residual, kInexactFinalFraction * threshold);
    krylov_iterations +=
        solver
            .Solve(policy, target, kInexactMaxKrylovIterations, v,
                   internal::PollDuring(options.on_iteration, iteration + 1))
            .iterations;
  }
  // Values that overflowed in the last evaluation: divergence, although the
  // iteration limit came first.
  if (summary.termination == Termination::kIterationLimit &&
      !std::all_of(v.begin(), v.end(),
                   [](double value) { return std::isfinite(value); })) {
    summary.termination = Termination::kDiverged;
  }
  result.values = std::move(v);
  FinishPlanning(
      mdp, options,
      PlanningAlgorithmName(PlanningAlgorithm::kInexactPolicyIteration),
      stopwatch, "improvement step", result);
  if (summary.answered()) {
    summary.message += "; " + Counted(krylov_iterations, "BiCGSTAB iteration");
  }
  return result;
}

}  // namespace bellman::internal
