#ifndef BELLMAN_ALGORITHMS_PLANNING_POLICY_EVALUATION_H_
#define BELLMAN_ALGORITHMS_PLANNING_POLICY_EVALUATION_H_

#include <span>
#include <vector>

#include "bellman/algorithms/planning/summary.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// V^pi solves (I - gamma P_pi) V = r_pi, where row s of P_pi is
// sum_a pi(a|s) P(.|s,a) and r_pi(s) = sum_a pi(a|s) r(s,a). Terminal states
// have empty rows, so V^pi = 0 there. gamma = 1 is accepted where every policy
// terminates.

struct EvaluationResult {
  std::vector<double> values;
  Summary summary;
};

// Exact: one sparse LU factorisation of I - gamma P_pi (Eigen's SparseLU with a
// COLAMD ordering). Its residual ||T_pi V - V||_inf is reported. Throws
// InvalidInput where the factorisation or the solve fails (a singular
// matrix) and where CheckDiscount refuses gamma or the rewards' range; values
// that are not finite anyway (gamma = 1, rewards times steps to termination
// beyond a double) give Termination::kDiverged. The same holds for the
// Krylov and iterative evaluations below (the iterative one checks each
// sweep's change).
EvaluationResult EvaluatePolicyExact(const Mdp& mdp,
                                     const DeterministicPolicy& policy,
                                     double gamma);
EvaluationResult EvaluatePolicyExact(const Mdp& mdp,
                                     const StochasticPolicy& policy,
                                     double gamma);

// The same system solved by BiCGSTAB (Jacobi-preconditioned) from
// `initial_guess` (empty: from 0), to a relative 2-norm residual of
// kKrylovRelativeTolerance; falls back to sparse LU if that fails. On large
// grids it is several times faster than LU, and policy iteration's successive
// values make good starting points.
inline constexpr double kKrylovRelativeTolerance = 1e-14;
inline constexpr int kKrylovMaxIterations = 10000;
EvaluationResult EvaluatePolicyKrylov(const Mdp& mdp,
                                      const DeterministicPolicy& policy,
                                      double gamma,
                                      std::span<const double> initial_guess);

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
