#ifndef BELLMAN_ALGORITHMS_PLANNING_POLICY_EVALUATION_H_
#define BELLMAN_ALGORITHMS_PLANNING_POLICY_EVALUATION_H_

#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "bellman/algorithms/planning/summary.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// V^pi solves (I - gamma P_pi) V = r_pi, where row s of P_pi is
// sum_a pi(a|s) P(.|s,a) and r_pi(s) = sum_a pi(a|s) r(s,a). Terminal states
// have empty rows, so V^pi = 0 there. gamma = 1 is accepted where the policy
// evaluated reaches a terminal state from every state (CheckPolicyDiscount in
// mdp/analysis.h), which makes I - P_pi invertible.

struct EvaluationResult {
  std::vector<double> values;
  Summary summary;
};

// Exact: one sparse LU factorisation of I - gamma P_pi (Eigen's SparseLU with a
// COLAMD ordering). Its residual ||T_pi V - V||_inf is reported. Throws
// InvalidInput where the factorisation or the solve fails (a singular
// matrix) and where CheckPolicyDiscount refuses gamma or the rewards' range;
// values that are not finite anyway (gamma = 1, rewards times steps to
// termination beyond a double) give Termination::kDiverged. The same holds for
// the Krylov and iterative evaluations below (the iterative one checks each
// sweep's change).
EvaluationResult EvaluatePolicyExact(const Mdp& mdp,
                                     const DeterministicPolicy& policy,
                                     double gamma);
EvaluationResult EvaluatePolicyExact(const Mdp& mdp,
                                     const StochasticPolicy& policy,
                                     double gamma);

// The same system solved by BiCGSTAB from `initial_guess` (empty: from 0),
// matrix-free on the model's own rows of pi (nothing is built or copied per
// policy), until the residual ||r_pi - (I - gamma P_pi) V||_inf of its
// recurrence is at most kKrylovRelativeTolerance times ||r_pi||_inf; falls
// back to sparse LU if that fails. On large grids it is several times faster
// than LU, and policy iteration's successive values make good starting
// points. Runs on ThreadCount(threads) threads; the values do not depend on
// the thread count (every sum is taken in the same blocks in the same order).
// `poll`, if set, is called every kKrylovPollIterations iterations; whatever
// it throws ends the solve (an interrupt during a long evaluation).
inline constexpr double kKrylovRelativeTolerance = 1e-14;
inline constexpr int kKrylovMaxIterations = 10000;
EvaluationResult EvaluatePolicyKrylov(const Mdp& mdp,
                                      const DeterministicPolicy& policy,
                                      double gamma,
                                      std::span<const double> initial_guess,
                                      int threads = 0,
                                      const std::function<void()>& poll = {});

// Iterations between two calls of a Krylov solve's `poll`: one iteration is
// two products by P_pi, so a poll costs nothing beside them.
inline constexpr int kKrylovPollIterations = 8;

namespace internal {

// The poll of a long evaluation within step `iteration` of a planner:
// on_iteration(iteration, NaN), no change yet, so that a callback that throws
// (an interrupt) ends the run within a few Krylov iterations rather than a
// whole evaluation. Empty when on_iteration is.
inline std::function<void()> PollDuring(
    const std::function<void(int iteration, double change)>& on_iteration,
    int iteration) {
  if (!on_iteration) return {};
  return [&on_iteration, iteration] {
    on_iteration(iteration, std::numeric_limits<double>::quiet_NaN());
  };
}

// BiCGSTAB (van der Vorst) on (I - gamma P_pi) v = r_pi for a deterministic
// pi, matrix-free: each product reads the rows (s, pi(s)) of the model. Its
// five work S-vectors are allocated once, so a planner that evaluates one
// policy after another allocates nothing per evaluation. Not thread-safe: one
// solver per thread of the caller.
class PolicyKrylovSolver {
 public:
  PolicyKrylovSolver(const Mdp& mdp, double gamma, int threads);

  struct Outcome {
    int iterations = 0;  // BiCGSTAB iterations (two products each)
    // ||r_pi - (I - gamma P_pi) v||_inf by the recurrence, at the start
    // (computed) and at the end; the recurrence drifts from the true residual
    // by rounding only.
    double initial_residual = 0.0;
    double residual = 0.0;
    bool reached = false;  // residual <= target
  };

  // Improves `v` (size S) in place until the residual is at most `target` or
  // `max_iterations` iterations have run. A breakdown (a zero denominator)
  // restarts from the current v. Values that stop being finite end it with
  // reached = false and a NaN residual. `poll` as in EvaluatePolicyKrylov.
  Outcome Solve(const DeterministicPolicy& policy, double target,
                int max_iterations, std::vector<double>& v,
                const std::function<void()>& poll = {});

 private:
  const Mdp& mdp_;
  double gamma_;
  int threads_;
  std::vector<double> r_, r_hat_, p_, q_, t_;
  std::vector<double> partial_sums_;  // two per block of states
};

}  // namespace internal

struct IterativeEvaluationOptions {
  double gamma = 0.9;
  // Stop after the first sweep whose sup-norm change is below this.
  double tolerance = 1e-3;
  int max_iterations = 1000;

  bool IsValid(std::string* error) const;
};

// Iterative: V_0 = 0, V_{k+1} = T_pi V_k until the change is below the
// tolerance.
EvaluationResult EvaluatePolicyIterative(
    const Mdp& mdp, const DeterministicPolicy& policy,
    const IterativeEvaluationOptions& options);

// ||T_pi v - v||_inf.
double PolicyBellmanResidual(const Mdp& mdp, const DeterministicPolicy& policy,
                             const std::vector<double>& v, double gamma);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNING_POLICY_EVALUATION_H_
