#include "bellman/algorithms/planning/policy_evaluation.h"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <functional>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/algorithms/planning/iteration_settings.h"
#include "bellman/algorithms/planning/threads.h"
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

// `takes(s, a)`: whether pi(a|s) > 0, the actions for_each_action visits.
template <typename ForEachAction>
EvaluationResult SolveExactly(const Mdp& mdp, double gamma,
                              const std::function<bool(int, int)>& takes,
                              ForEachAction for_each_action) {
  CheckPolicyDiscount(mdp, gamma, takes);
  const Stopwatch stopwatch;
  const EvaluationSystem system = BuildSystem(mdp, gamma, for_each_action);
  return Finish(system, SolveByLu(system), gamma, "exact-evaluation",
                "solved by sparse LU", 1, stopwatch);
}

// Finish for a solve that built no matrix: the residual from the model's
// rows of pi.
EvaluationResult FinishMatrixFree(const Mdp& mdp,
                                  const DeterministicPolicy& policy,
                                  std::vector<double> v, double gamma,
                                  const char* algorithm, std::string message,
                                  int iterations, const Stopwatch& stopwatch) {
  EvaluationResult result;
  Summary& summary = result.summary;
  summary.algorithm = algorithm;
  summary.iterations = iterations;
  summary.termination = Termination::kConverged;
  summary.message = std::move(message);
  summary.bellman_residual = PolicyBellmanResidual(mdp, policy, v, gamma);
  if (gamma < 1.0)
    summary.value_error_bound = summary.bellman_residual / (1.0 - gamma);
  summary.seconds = stopwatch.Seconds();
  result.values = std::move(v);
  return result;
}

}  // namespace

EvaluationResult EvaluatePolicyExact(const Mdp& mdp,
                                     const DeterministicPolicy& policy,
                                     double gamma) {
  ValidatePolicy(mdp, policy);
  return SolveExactly(
      mdp, gamma, [&](int s, int a) { return policy[s] == a; },
      [&](int s, auto&& f) { f(policy[s], 1.0); });
}

EvaluationResult EvaluatePolicyExact(const Mdp& mdp,
                                     const StochasticPolicy& policy,
                                     double gamma) {
  policy.Validate(mdp);
  return SolveExactly(
      mdp, gamma, [&](int s, int a) { return policy.probability(s, a) > 0.0; },
      [&](int s, auto&& f) {
        for (int a = 0; a < mdp.num_actions(); ++a) {
          const double weight = policy.probability(s, a);
          if (weight > 0.0) f(a, weight);
        }
      });
}

EvaluationResult EvaluatePolicyKrylov(const Mdp& mdp,
                                      const DeterministicPolicy& policy,
                                      double gamma,
                                      std::span<const double> initial_guess,
                                      int threads,
                                      const std::function<void()>& poll) {
  ValidatePolicy(mdp, policy);
  CheckPolicyDiscount(mdp, gamma, [&](int s, int a) { return policy[s] == a; });
  std::string error;
  if (!ThreadSettingIsValid(threads, &error)) throw InvalidInput(error);
  if (!initial_guess.empty() &&
      static_cast<int>(initial_guess.size()) != mdp.num_states()) {
    throw InvalidInput(internal::StrFormat(
        "policy evaluation: initial guess has %zu values for "
        "%d states",
        initial_guess.size(), mdp.num_states()));
  }
  const Stopwatch stopwatch;
  std::vector<double> v(mdp.num_states(), 0.0);
  if (!initial_guess.empty()) {
    std::copy(initial_guess.begin(), initial_guess.end(), v.begin());
  }
  const internal::CsrView model(mdp);
  double largest_reward = 0.0;
  for (int s = 0; s < model.num_states; ++s) {
    largest_reward =
        std::max(largest_reward,
                 std::abs(model.expected_rewards[model.row(s, policy[s])]));
  }
  // With no reward V^pi = 0, which a relative target of 0 would only find
  // from 0.
  if (largest_reward == 0.0) std::fill(v.begin(), v.end(), 0.0);
  internal::PolicyKrylovSolver solver(mdp, gamma, threads);
  const internal::PolicyKrylovSolver::Outcome outcome =
      solver.Solve(policy, kKrylovRelativeTolerance * largest_reward,
                   kKrylovMaxIterations, v, poll);
  if (outcome.reached) {
    return FinishMatrixFree(
        mdp, policy, std::move(v), gamma, "krylov-evaluation",
        "solved by BiCGSTAB in " +
            internal::Counted(outcome.iterations, "iteration"),
        outcome.iterations, stopwatch);
  }
  const EvaluationSystem system =
      BuildSystem(mdp, gamma, [&](int s, auto&& f) { f(policy[s], 1.0); });
  return Finish(system, SolveByLu(system), gamma, "krylov-evaluation",
                "BiCGSTAB did not converge; solved by sparse LU", 1, stopwatch);
}

namespace internal {
namespace {

// The sums of the solver are taken per block of this many states, and the
// blocks' sums added in block order, so that they come out the same to the
// last bit on any number of threads.
constexpr int kBlockStates = 4096;

// Runs body(begin, end, slots) over the blocks of [0, S) on `threads` threads;
// `slots` points at the block's two entries of `partial_sums`.
template <typename Body>
void ForEachBlock(int S, int threads, std::vector<double>& partial_sums,
                  Body body) {
  const int blocks = (S + kBlockStates - 1) / kBlockStates;
#pragma omp parallel for num_threads(threads) schedule(static) if (blocks > 1)
  for (int b = 0; b < blocks; ++b) {
    const int begin = b * kBlockStates;
    body(begin, std::min(S, begin + kBlockStates), &partial_sums[2 * b]);
  }
}

// The blocks' entries `slot` (0 or 1), added in block order.
double AddBlocks(const std::vector<double>& partial_sums, int slot) {
  double total = 0.0;
  for (size_t k = slot; k < partial_sums.size(); k += 2) {
    total += partial_sums[k];
  }
  return total;
}

double LargestOfBlocks(const std::vector<double>& partial_sums, int slot) {
  double largest = 0.0;
  for (size_t k = slot; k < partial_sums.size(); k += 2) {
    largest = MaxKeepingNaN(largest, partial_sums[k]);
  }
  return largest;
}

// sum_s' P(s'|s,a) x(s') for a row.
double ExpectedNext(const CsrView& model, int64_t row, const double* x) {
  double expected = 0.0;
  for (int32_t k = model.offsets[row]; k < model.offsets[row + 1]; ++k) {
    expected += model.probabilities[k] * x[model.next_states[k]];
  }
  return expected;
}

}  // namespace

PolicyKrylovSolver::PolicyKrylovSolver(const Mdp& mdp, double gamma,
                                       int threads)
    : mdp_(mdp),
      gamma_(gamma),
      threads_(ThreadCount(threads)),
      r_(mdp.num_states()),
      r_hat_(mdp.num_states()),
      p_(mdp.num_states()),
      q_(mdp.num_states()),
      t_(mdp.num_states()),
      partial_sums_(2 *
                    ((mdp.num_states() + kBlockStates - 1) / kBlockStates)) {}

PolicyKrylovSolver::Outcome PolicyKrylovSolver::Solve(
    const DeterministicPolicy& policy, double target, int max_iterations,
    std::vector<double>& v, const std::function<void()>& poll) {
  const CsrView model(mdp_);
  const int S = model.num_states;
  const double gamma = gamma_;
  const int* pi = policy.data();
  double* x = v.data();
  double* r = r_.data();
  double* r_hat = r_hat_.data();
  double* p = p_.data();
  double* q = q_.data();
  double* t = t_.data();
  auto row = [&](int i) { return model.row(i, pi[i]); };
  // (I - gamma P_pi) y at state i.
  auto apply = [&](const double* y, int i) {
    return y[i] - gamma * ExpectedNext(model, row(i), y);
  };

  Outcome outcome;
  // r = r_pi - (I - gamma P_pi) x, computed.
  ForEachBlock(S, threads_, partial_sums_,
               [&](int begin, int end, double* slots) {
                 double largest = 0.0;
                 for (int i = begin; i < end; ++i) {
                   r[i] = model.ActionValue(row(i), x, gamma) - x[i];
                   largest = MaxKeepingNaN(largest, std::abs(r[i]));
                 }
                 slots[0] = largest;
               });
  outcome.initial_residual = outcome.residual =
      LargestOfBlocks(partial_sums_, 0);
  if (!std::isfinite(outcome.residual)) return outcome;
  if (outcome.residual > target) {
    // First x <- T_pi x = x + r, whose residual gamma P_pi r costs one
    // product: the start from T_pi x saves more BiCGSTAB iterations than the
    // product costs (over a run of inexact policy iteration on the 256x256
    // lake at gamma 0.99, 92 greedy steps and 410 iterations against 104 and
    // 460).
    ForEachBlock(
        S, threads_, partial_sums_, [&](int begin, int end, double* slots) {
          double largest = 0.0;
          for (int i = begin; i < end; ++i) {
            t[i] = gamma * ExpectedNext(model, row(i), r);
            x[i] += r[i];
            largest = MaxKeepingNaN(largest, std::abs(t[i]) + 0.0 * x[i]);
          }
          slots[0] = largest;
        });
    std::swap(r, t);
    outcome.residual = LargestOfBlocks(partial_sums_, 0);
    if (!std::isfinite(outcome.residual)) return outcome;
  }
  // The iteration runs on r / scale, scale a power of 2 (so that scaling is
  // exact) near ||r||_inf: its dot products square the residuals, which for
  // values near the largest double would overflow.
  const double scale = outcome.residual > 0.0
                           ? std::ldexp(1.0, std::ilogb(outcome.residual))
                           : 1.0;
  double rescale = 1.0 / scale;
  // BiCGSTAB's intermediate residual s = r - alpha A p replaces r, which is
  // not needed again until s gives the next r: one S-vector less.
  double* s = r;

  double rho = 0.0, rho_old = 1.0, alpha = 1.0, omega = 1.0;
  bool restart = true;
  while (outcome.residual > target && outcome.iterations < max_iterations) {
    if (restart) {
      // At the start and after a breakdown (the shadow residual orthogonal
      // to r or to A p): the shadow residual becomes r.
      ForEachBlock(S, threads_, partial_sums_,
                   [&](int begin, int end, double* slots) {
                     double squares = 0.0;
                     for (int i = begin; i < end; ++i) {
                       r[i] *= rescale;
                       r_hat[i] = r[i];
                       p[i] = q[i] = 0.0;
                       squares += r[i] * r[i];
                     }
                     slots[0] = squares;
                   });
      rho = AddBlocks(partial_sums_, 0);
      rho_old = alpha = omega = 1.0;
      rescale = 1.0;
      restart = false;
    }
    ++outcome.iterations;
    if (poll && outcome.iterations % kKrylovPollIterations == 0) poll();
    const double beta = (rho / rho_old) * (alpha / omega);
    ForEachBlock(S, threads_, partial_sums_, [&](int begin, int end, double*) {
      for (int i = begin; i < end; ++i)
        p[i] = r[i] + beta * (p[i] - omega * q[i]);
    });
    ForEachBlock(S, threads_, partial_sums_,
                 [&](int begin, int end, double* slots) {
                   double dot = 0.0;
                   for (int i = begin; i < end; ++i) {
                     q[i] = apply(p, i);
                     dot += r_hat[i] * q[i];
                   }
                   slots[0] = dot;
                 });
    const double r_hat_q = AddBlocks(partial_sums_, 0);
    alpha = rho / r_hat_q;
    if (r_hat_q == 0.0 || !std::isfinite(alpha)) {
      restart = true;
      continue;
    }
    ForEachBlock(S, threads_, partial_sums_, [&](int begin, int end, double*) {
      for (int i = begin; i < end; ++i) s[i] -= alpha * q[i];
    });
    ForEachBlock(S, threads_, partial_sums_,
                 [&](int begin, int end, double* slots) {
                   double ts = 0.0, tt = 0.0;
                   for (int i = begin; i < end; ++i) {
                     t[i] = apply(s, i);
                     ts += t[i] * s[i];
                     tt += t[i] * t[i];
                   }
                   slots[0] = ts;
                   slots[1] = tt;
                 });
    const double tt = AddBlocks(partial_sums_, 1);
    // tt = 0 only where s = 0: x + alpha p solves the system.
    omega = tt > 0.0 ? AddBlocks(partial_sums_, 0) / tt : 0.0;
    ForEachBlock(
        S, threads_, partial_sums_, [&](int begin, int end, double* slots) {
          double largest = 0.0, dot = 0.0;
          for (int i = begin; i < end; ++i) {
            x[i] += scale * (alpha * p[i] + omega * s[i]);
            r[i] -= omega * t[i];  // r is s
            // 0 x[i] is NaN where x[i] overflowed, which the
            // recurrence of r alone would not show.
            largest = MaxKeepingNaN(largest, std::abs(r[i]) + 0.0 * x[i]);
            dot += r_hat[i] * r[i];
          }
          slots[0] = largest;
          slots[1] = dot;
        });
    outcome.residual = scale * LargestOfBlocks(partial_sums_, 0);
    if (!std::isfinite(outcome.residual)) return outcome;
    rho_old = rho;
    rho = AddBlocks(partial_sums_, 1);
    if (omega == 0.0 || rho == 0.0) restart = true;
  }
  outcome.reached = outcome.residual <= target;
  return outcome;
}

}  // namespace internal

bool IterativeEvaluationOptions::IsValid(std::string* error) const {
  return IterationSettingsAreValid(gamma, tolerance, max_iterations, error);
}

EvaluationResult EvaluatePolicyIterative(
    const Mdp& mdp, const DeterministicPolicy& policy,
    const IterativeEvaluationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  ValidatePolicy(mdp, policy);
  CheckPolicyDiscount(mdp, options.gamma,
                      [&](int s, int a) { return policy[s] == a; });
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
