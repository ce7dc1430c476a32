#ifndef BELLMAN_ALGORITHMS_LP_LP_PLANNING_H_
#define BELLMAN_ALGORITHMS_LP_LP_PLANNING_H_

#include "bellman/algorithms/planning/planning.h"
#include "bellman/backends/lp_problem.h"
#include "bellman/backends/lp_solver.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// Planning by linear programming: V* is the least V that satisfies every
// Bellman inequality, so it solves the primal LP
//
//   minimise    sum_s V(s)
//   subject to  V(s) - gamma sum_s' P(s'|s,a) V(s') >= r(s,a)
//                                     for every non-terminal s and every a
//                                     available in s (no row for the others)
//               V(s) = 0              for every terminal s
//               V(s) >= min(0, min r) / (1 - gamma)        (gamma < 1,
//                                                           started cold)
//
// (any positive weights in the objective give the same V*; 1 keeps the
// coefficients of order 1). Each row is one row of the model's CSR matrix: the
// entry of V(s) itself is 1 - gamma P(s|s,a), a wall bump's self-loop summed
// into the diagonal; terminal next states are left out, their V being 0. The
// lower bound holds for the value of every policy, so it cuts nothing off; it
// gives the dual simplex a dual feasible start (every V at its bound, cost 1).
// Without it GLPK's dual simplex failed on random lakes from 32x32 on (with it,
// from about 56x56) and once returned a wrong "optimum", and CLP was 4 to 6
// times slower on 64x64 lakes (docs/irl.md, "LP planning").
//
// Started cold, from every V at that bound, GLPK's dual simplex failed on a
// 64x64 lake (a basis it took for singular, GLP_EFAIL) and its primal simplex
// then took 47,802 pivots; the cause was GLPK's loose LU pivoting, which its
// adapter now tightens, and the dual simplex still needs 6,918 pivots, CLP's
// about 4,900. So PlanByLinearProgram starts from the basis of a policy
// (PolicyBasis): the policy's row of each state tight, every V basic. Its
// basis matrix is I - gamma P_pi, whose condition number is at most
// (1 + gamma) / (1 - gamma), and its duals, the discounted visits of the
// policy from every state, are never negative: the basis is dual feasible
// whatever the policy and optimal when the policy is. The lower bound is then
// left out, V free: GLPK shifts each column by its lower bound, and at
// gamma = 1 - 1e-9 a bound of -1e9 beside values of order 1 left V on a grid
// of 2^-23 (a residual of 4e-7 on the 8x8 lake, a bound of 357; 1e-14 free). On
// the 64x64 lake at gamma 0.9 GLPK's dual simplex took 1,307 pivots from the
// greedy policy of one sweep, 29 from that of 20 sweeps and none from 50 on.

// Value iteration's sweeps before the LP starts from its greedy policy (fewer
// when the change between sweeps falls below kLpStartTolerance times the
// largest |reward|).
inline constexpr int kLpStartSweeps = 10000;
inline constexpr double kLpStartTolerance = 1e-10;

// Backends stop within 10x their primal tolerance on the worlds we tried; a
// residual 100 times that is a wrong answer, not rounding.
inline constexpr double kLpPlanningResidualFactor = 1000.0;

// The LP above; column s is V(s), row k is the k-th available non-terminal
// (s, a) in row order (action-major, as the model stores them). Throws
// InvalidInput for gamma outside [0, 1]; whether the model allows gamma = 1 is
// CheckDiscount's question, which PlanByLinearProgram asks. Whether the LP
// holds the lower bound on V above (for a cold start) or none.
enum class LpValueBound { kLowest, kNone };
LpProblem BuildOptimalValueLp(const Mdp& mdp, double gamma,
                              LpValueBound bound = LpValueBound::kLowest);

// The basis of BuildOptimalValueLp(mdp, gamma, either bound) in which the row
// of (s, policy[s]) is tight (kAtLower) for every non-terminal s, every other
// row and every non-terminal V(s) basic, and every terminal V(s) at its fixed
// 0. policy must be valid for mdp. Nonsingular for gamma < 1, and at gamma = 1
// for a policy that reaches a terminal state from everywhere.
LpBasis PolicyBasis(const Mdp& mdp, const DeterministicPolicy& policy);

// Solves that LP with `solver`, from the PolicyBasis of value iteration's
// greedy policy (kLpStartSweeps) where the method warm starts, and reads V*
// from its primal solution; the
// policy is greedy in V* (ties to the lowest action within
// options.tie_tolerance, relative for rewards far from order 1: divided by
// 2^LpScalingExponent(max(|V|_inf, |r|_inf))) and the summary's residual and
// bounds come from the same one-pass helper the other planners use. Of
// `options` only gamma, tie_tolerance and threads (of the starting sweeps)
// apply (the algorithm, tolerance, epsilon and iteration fields belong to the
// iterative planners: an LP is solved to its optimum, never stopped early);
// the LP's limits are in `lp_options`.
//
// Accuracy: the backends stop within their feasibility tolerances (1e-7 by
// default, relative, CLP's on its scaled problem), so V is within about 1e-6
// of V* (Bellman residuals of 1e-15 to 1e-6 measured) rather than at machine
// precision; the summary's residual and bounds say how far, as for the
// iterative planners.
//
// Summary: algorithm "lp" (PlanningAlgorithm::kLinearProgram), iterations = the
// backend's simplex iterations, termination kConverged when the LP is optimal.
// Any other outcome is not an exception: termination is kFailed, message names
// the backend, its status and its own words, and values and policy are empty.
// That includes an answer the backend calls optimal whose Bellman residual
// exceeds kLpPlanningResidualFactor x primal tolerance x max(|V|_inf, |r|_inf)
// (relative, so that the check means the same for rewards of 1e-300 and of
// 1e300): that is no rounding but a wrong vertex.
//
// Scaling: V* scales with the rewards (c r gives c V*), and LpSolver::Solve
// solves the LP scaled to order 1, so rewards of any finite magnitude are
// solved as accurately as rewards of order 1. `lp_result`, when given, receives
// the backend's result as it came (status, message, iterations, seconds, primal
// = V).
//
// Throws InvalidInput for invalid options or lp_options, or a gamma the model
// does not allow.
PlanningResult PlanByLinearProgram(const Mdp& mdp,
                                   const PlanningOptions& options,
                                   const LpSolver& solver,
                                   const LpOptions& lp_options = {},
                                   LpResult* lp_result = nullptr);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_LP_LP_PLANNING_H_
