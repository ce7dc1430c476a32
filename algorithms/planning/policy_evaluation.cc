#include "bellman/algorithms/planning/policy_evaluation.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <cmath>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/algorithms/planning/iteration_settings.h"
#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

// The linear system of policy evaluation, I - gamma P_pi and r_pi, with pi
// given as the weight of each action in each state: for_each_action(s, f) calls
// f(a, pi(a|s)) for the actions with weight > 0.
struct EvaluationSystem {
  SparseMatrix matrix;
  Eigen::VectorXd rewards;
};

template <typename ForEachAction>
EvaluationSystem BuildSystem(const Mdp& mdp, double gamma,
                             ForEachAction for_each_action) {
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  std::vector<Eigen::Triplet<double, int>> triplets;
  triplets.reserve(mdp.num_entries() / mdp.num_actions() + S);
  EvaluationSystem system{SparseMatrix(S, S), Eigen::VectorXd::Zero(S)};
  for (int s = 0; s < S; ++s) {
    triplets.emplace_back(s, s, 1.0);
    for_each_action(s, [&](int a, double weight) {
      const int64_t row = model.row(s, a);
      system.rewards[s] += weight * model.expected_rewards[row];
      for (int32_t k = model.offsets[row]; k < model.offsets[row + 1]; ++k) {
        triplets.emplace_back(s, model.next_states[k],
                              -gamma * weight * model.probabilities[k]);
      }
    });
  }
  system.matrix.setFromTriplets(triplets.begin(), triplets.end());
  return system;
}

Eigen::VectorXd SolveByLu(const EvaluationSystem& system) {
  Eigen::SparseLU<SparseMatrix, Eigen::COLAMDOrdering<int>> lu;
  lu.compute(system.matrix);
  if (lu.info() != Eigen::Success) {
    throw InvalidInput("policy evaluation: I - gamma P_pi is singular (" +
                       lu.lastErrorMessage() + ")");
  }
  Eigen::VectorXd v = lu.solve(system.rewards);
  if (lu.info() != Eigen::Success) {
    throw InvalidInput("policy evaluation: the sparse LU solve failed (" +
                       lu.lastErrorMessage() + ")");
  }
  return v;
}

EvaluationResult Finish(const EvaluationSystem& system,
                        const Eigen::VectorXd& v, double gamma,
                        const char* algorithm, std::string message,
                        int iterations, const Stopwatch& stopwatch) {
  EvaluationResult result;
  result.values.assign(v.data(), v.data() + v.size());
  Summary& summary = result.summary;
  summary.algorithm = algorithm;
  summary.iterations = iterations;
  summary.seconds = stopwatch.Seconds();
  // The model's values fit a double wherever gamma < 1 (CheckValueRange); at
  // gamma = 1 they are the rewards times the steps to termination, which can
  // overflow.
  if (!v.allFinite()) {
    summary.termination = Termination::kDiverged;
    summary.message =
        DivergedMessage("values", "the linear solve", kRewardsOverflow);
    return result;
  }
  summary.termination = Termination::kConverged;
  summary.message = std::move(message);
  // ||r_pi + gamma P_pi V - V||_inf, the residual of the solve.
  summary.bellman_residual =
      (system.matrix * v - system.rewards).lpNorm<Eigen::Infinity>();
  if (gamma < 1.0)
    summary.value_error_bound = summary.bellman_residual / (1.0 - gamma);
  return result;
}

template <typename ForEachAction>
EvaluationResult SolveExactly(const Mdp& mdp, double gamma,
                              ForEachAction for_each_action) {
  CheckDiscount(mdp, gamma);
  const Stopwatch stopwatch;
  const EvaluationSystem system = BuildSystem(mdp, gamma, for_each_action);
  return Finish(system, SolveByLu(system), gamma, "exact-evaluation",
                "solved by sparse LU", 1, stopwatch);
}

}  // namespace

EvaluationResult EvaluatePolicyExact(const Mdp& mdp,
                                     const DeterministicPolicy& policy,
                                     double gamma) {
  ValidatePolicy(mdp, policy);
  return SolveExactly(mdp, gamma, [&](int s, auto&& f) { f(policy[s], 1.0); });
}

EvaluationResult EvaluatePolicyExact(const Mdp& mdp,
                                     const StochasticPolicy& policy,
                                     double gamma) {
  policy.Validate(mdp);
  return SolveExactly(mdp, gamma, [&](int s, auto&& f) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      const double weight = policy.probability(s, a);
      if (weight > 0.0) f(a, weight);
    }
  });
}

EvaluationResult EvaluatePolicyKrylov(const Mdp& mdp,
                                      const DeterministicPolicy& policy,
                                      double gamma,
                                      std::span<const double> initial_guess) {
  ValidatePolicy(mdp, policy);
  CheckDiscount(mdp, gamma);
  if (!initial_guess.empty() &&
      static_cast<int>(initial_guess.size()) != mdp.num_states()) {
    throw InvalidInput(internal::StrFormat(
        "policy evaluation: initial guess has %zu values for "
        "%d states",
        initial_guess.size(), mdp.num_states()));
  }
  const Stopwatch stopwatch;
  const EvaluationSystem system =
      BuildSystem(mdp, gamma, [&](int s, auto&& f) { f(policy[s], 1.0); });
  // BiCGSTAB's time is its matrix-vector products, which are row-wise dot
  // products on a row-major copy and scatters on the column-major matrix that
  // LU needs: the copy halves policy iteration's time on a 256x256 lake.
  const Eigen::SparseMatrix<double, Eigen::RowMajor, int> rows = system.matrix;
  Eigen::BiCGSTAB<Eigen::SparseMatrix<double, Eigen::RowMajor, int>,
                  Eigen::DiagonalPreconditioner<double>>
      solver;
  solver.setTolerance(kKrylovRelativeTolerance);
  solver.setMaxIterations(kKrylovMaxIterations);
  solver.compute(rows);
  Eigen::VectorXd v;
  if (!initial_guess.empty()) {
    v = solver.solveWithGuess(system.rewards,
                              Eigen::Map<const Eigen::VectorXd>(
                                  initial_guess.data(), initial_guess.size()));
  } else {
    v = solver.solve(system.rewards);
  }
  // BiCGSTAB can break down into NaN and still report success.
  if (solver.info() == Eigen::Success && v.allFinite()) {
    return Finish(system, v, gamma, "krylov-evaluation",
                  "solved by BiCGSTAB in " +
                      internal::Counted(solver.iterations(), "iteration"),
                  static_cast<int>(solver.iterations()), stopwatch);
  }
  return Finish(system, SolveByLu(system), gamma, "krylov-evaluation",
                "BiCGSTAB did not converge; solved by sparse LU", 1, stopwatch);
}

bool IterativeEvaluationOptions::IsValid(std::string* error) const {
  return IterationSettingsAreValid(gamma, tolerance, max_iterations, error);
}

EvaluationResult EvaluatePolicyIterative(
    const Mdp& mdp, const DeterministicPolicy& policy,
    const IterativeEvaluationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  ValidatePolicy(mdp, policy);
  CheckDiscount(mdp, options.gamma);
  const Stopwatch stopwatch;
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  std::vector<double> v(S, 0.0), next(S, 0.0);
  EvaluationResult result;
  Summary& summary = result.summary;
  summary.algorithm = "iterative-evaluation";
  summary.termination = Termination::kIterationLimit;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    double change = 0.0;
    for (int s = 0; s < S; ++s) {
      next[s] =
          model.ActionValue(model.row(s, policy[s]), v.data(), options.gamma);
      change = internal::MaxKeepingNaN(change, std::abs(next[s] - v[s]));
    }
    v.swap(next);
    summary.iterations = iteration;
    summary.last_change = change;
    summary.change_history.push_back(change);
    if (!std::isfinite(change)) {
      summary.termination = Termination::kDiverged;
      break;
    }
    if (change < options.tolerance) {
      summary.termination = Termination::kConverged;
      break;
    }
  }
  if (summary.termination == Termination::kDiverged) {
    summary.message = DivergedMessage(
        "values", internal::Counted(summary.iterations, "sweep"),
        kRewardsOverflow);
    summary.seconds = stopwatch.Seconds();
    result.values = std::move(v);
    return result;
  }
  summary.message =
      summary.converged()
          ? internal::StrFormat(
                "converged in %s (last change %.3g < %.3g)",
                internal::Counted(summary.iterations, "sweep").c_str(),
                summary.last_change, options.tolerance)
          : internal::StrFormat(
                "NOT CONVERGED: stopped at the limit of %s (last change "
                "%.3g >= %.3g)",
                internal::Counted(summary.iterations, "sweep").c_str(),
                summary.last_change, options.tolerance);
  summary.bellman_residual =
      PolicyBellmanResidual(mdp, policy, v, options.gamma);
  if (options.gamma < 1.0) {
    summary.value_error_bound =
        summary.bellman_residual / (1.0 - options.gamma);
  }
  summary.seconds = stopwatch.Seconds();
  result.values = std::move(v);
  return result;
}

double PolicyBellmanResidual(const Mdp& mdp, const DeterministicPolicy& policy,
                             const std::vector<double>& v, double gamma) {
  const internal::CsrView model(mdp);
  double residual = 0.0;
  for (int s = 0; s < model.num_states; ++s) {
    const double backup =
        model.ActionValue(model.row(s, policy[s]), v.data(), gamma);
    residual = internal::MaxKeepingNaN(residual, std::abs(backup - v[s]));
  }
  return residual;
}

}  // namespace bellman
