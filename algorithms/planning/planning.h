#ifndef BELLMAN_ALGORITHMS_PLANNING_PLANNING_H_
#define BELLMAN_ALGORITHMS_PLANNING_PLANNING_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/algorithms/planning/greedy.h"
#include "bellman/algorithms/planning/summary.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// Planning: V* and an optimal policy of a known model. These are Plan()'s
// choices; the planner registry (algorithms/planners.h) lists every planner,
// these and any that need more than this library, and is what a command line
// or a test iterates over.
enum class PlanningAlgorithm {
  // V_0 = 0; V_{k+1} = T V_k for every state at once; stop after the first
  // sweep with ||V_{k+1} - V_k||_inf < tolerance. iterations = sweeps. The
  // course's algorithm.
  kValueIteration,
  // The same, but each state's new value is used by the states after it in
  // the same sweep (Gauss-Seidel); stops on the same rule. The states go in
  // internal::GaussSeidelOrder's order (sweeps.h): the natural one on small
  // models, bands of rows (even bands, then odd) on large grids, so that the
  // bands of one parity run on threads at once.
  kGaussSeidel,
  // Howard: from the initial policy (action 0 everywhere unless given),
  // evaluate, then switch a state to its best action only where that is
  // certainly better than the current one: by more than the error the
  // evaluation and the rounding can put into the computed Q-values (2 gamma
  // delta + 2 rho, with delta <= (||T_pi V - V|| + rho) / (1 - gamma) the
  // evaluation's error and rho the rounding of one backup), or by more than
  // the tie tolerance where that is smaller. So every switch improves V^pi
  // (no cycling on round-off) and the answer is as accurate as its evaluation
  // allows. Stop when no state switches. iterations = improvement steps, the
  // last (which changes nothing) included.
  kPolicyIteration,
  // From V_0 = 0: take a greedy policy of V (keeping the current action where
  // it attains max_a Q) and the residual ||T V - V|| of the true max; stop
  // when that is below the tolerance, else apply that policy's T_pi
  // `evaluation_sweeps` times (the first is T V itself). iterations =
  // improvement steps.
  kModifiedPolicyIteration,
  // Policy iteration as an inexact Newton method: each evaluation by
  // BiCGSTAB from the last values, only as far as the current residual
  // warrants; stops on the tolerance (Bellman residual) or epsilon rule.
  // iterations = greedy steps. See inexact_policy_iteration.h.
  kInexactPolicyIteration,
  // The primal LP of V*, solved by an LP backend: PlanByLinearProgram in
  // lp_planning.h, which takes the solver. Plan() has none and refuses it.
  kLinearProgram,
};

// Command-line names: "value-iteration", "gauss-seidel", "policy-iteration",
// "modified-policy-iteration", "inexact-policy-iteration", "lp".
const char* PlanningAlgorithmName(PlanningAlgorithm algorithm);
// Throws InvalidInput listing the valid names.
PlanningAlgorithm ParsePlanningAlgorithm(std::string_view name);
std::vector<std::string> PlanningAlgorithmNames();

struct PlanningOptions {
  PlanningAlgorithm algorithm = PlanningAlgorithm::kValueIteration;
  // In [0, 1]; 1 only on a stochastic shortest path (CheckDiscount in
  // mdp/analysis.h: a policy reaches a terminal state from every state, and
  // every action that a policy can repeat for ever without terminating loses
  // reward), and for modified and inexact policy iteration only where every
  // policy terminates. At gamma = 1 policy iteration starts, unless given an
  // initial policy, from a proper one (ProperPolicy) when action 0
  // everywhere is not, and no bound on |V - V*| is certified (NaN).
  double gamma = 0.9;
  // Sup-norm change (value iteration) or Bellman residual (modified PI) to stop
  // at.
  double tolerance = 1e-3;
  // > 0: stop as soon as the certified bound ||V - V*||_inf <= epsilon holds
  // for the values returned, in place of the `tolerance` rule; 0: off (the
  // course's rule alone). Needs gamma < 1. The bounds, with rho the rounding
  // of one computed backup (at most (n + 4) DBL_EPSILON (max |r| + gamma
  // ||V||), n the longest row):
  //   value iteration, Gauss-Seidel, after a sweep changing V by c:
  //     ||V_k - V*|| <= (gamma c + rho) / (1 - gamma)
  //   (T and its Gauss-Seidel form are gamma-contractions with fixed point V*:
  //   ||V_k - V*|| <= gamma ||V_{k-1} - V*|| + rho
  //                <= gamma (c + ||V_k - V*||) + rho);
  //   policy iteration, modified PI, on the values V of a greedy step:
  //     ||V - V*|| <= (||T V - V|| + rho) / (1 - gamma)
  //   (||V - V*|| <= ||V - T V|| + ||T V - T V*|| <= eps + gamma ||V - V*||).
  // The LP cannot stop early: its answer is refused (Termination::kFailed)
  // when its certified bound is above epsilon.
  double epsilon = 0.0;
  int max_iterations = 1000;
  // Modified policy iteration: applications of T_pi per improvement step.
  int evaluation_sweeps = 20;
  // Policy iteration: where to start; empty means action 0 in every state.
  DeterministicPolicy initial_policy;
  double tie_tolerance = kDefaultTieTolerance;
  // The planners of the other criteria (algorithms/planners.h) read these;
  // Plan() ignores them. finite-horizon: the decisions to plan for, >= 1
  // (finite_horizon.h). relative-value-iteration: the tau of the aperiodicity
  // transform, in (0, 1] (average_reward.h).
  int horizon = 0;
  double aperiodicity = 0.5;
  // Threads of the sweep kernels; 0: every core (ThreadCount in threads.h).
  // Every planner's answer is the same, to the bit, for every value.
  int threads = 0;
  // Called after every sweep or improvement step with its number and the
  // change it recorded (NaN for policy iteration's first step, which has
  // nothing to compare with), for a progress line: algorithms never print.
  // Also called within a step, with the step's number and change NaN, every
  // kKrylovPollIterations iterations of a Krylov evaluation (policy and
  // inexact policy iteration), so that a callback that throws (an interrupt)
  // ends a run promptly. Empty: not called.
  std::function<void(int iteration, double change)> on_iteration;

  // Checks what can be checked without the model; Plan() also checks gamma = 1
  // and the initial policy against the model.
  bool IsValid(std::string* error) const;
};

struct PlanningResult {
  std::vector<double> values;  // by state; 0 on terminal states
  // Greedy in `values`, ties to the lowest action; policy iteration's is the
  // policy it evaluated last, which on a tie kept its earlier action.
  DeterministicPolicy policy;
  Summary summary;
  // finite-horizon only (values = stage_values[0], policy =
  // stage_policies[0]): FiniteHorizonResult's stages.
  std::vector<std::vector<double>> stage_values;
  std::vector<DeterministicPolicy> stage_policies;
  // relative-value-iteration only (values = the bias): the certified interval
  // of the optimal gain, AverageRewardResult's; NaN otherwise.
  double gain_lower = std::numeric_limits<double>::quiet_NaN();
  double gain_upper = std::numeric_limits<double>::quiet_NaN();
};

// Runs options.algorithm. Throws InvalidInput for invalid options, and for
// rewards whose values would overflow a double (CheckDiscount). Hitting the
// iteration limit is not an exception but Termination::kIterationLimit, with
// the summary's message saying so; values that stop being finite (only
// possible at gamma = 1, where no bound precedes the run) end it at that
// sweep or step with Termination::kDiverged and no usable values.
PlanningResult Plan(const Mdp& mdp, const PlanningOptions& options);

namespace internal {

// (residual + rho) / (1 - gamma): the certified ||V - V*||_inf of `values`
// whose computed Bellman residual is `residual`, rho bounding the rounding of
// one computed backup (planning.cc). Infinite at gamma = 1.
double CertifiedValueBound(const Mdp& mdp, const std::vector<double>& values,
                           double gamma, double residual);

// The certified bounds of `values` with the policy returned beside them, from
// `residual` = ||T V - V||_inf: summary.value_error_bound becomes the smaller
// of the one the planner put there (NaN: none) and (residual + rho) /
// (1 - gamma), rho bounding the rounding of the computed backups; and
// summary.policy_loss_bound that plus (||T_pi V - V|| + rho) / (1 - gamma),
// which holds for `policy` however its ties were broken. NaN both at gamma = 1.
// FinishPlanning calls it; so does a planner that fills its summary itself.
void SetCertifiedBounds(const Mdp& mdp, const std::vector<double>& values,
                        const DeterministicPolicy& policy, double gamma,
                        double residual, Summary& summary);
// The same from the numbers it measures on the model: `policy_residual` =
// ||T_pi V - V||_inf and `rho` = BackupRoundingBound(...), for a planner whose
// model is not an Mdp (the distributed engine, whose rows are spread over
// processes).
void SetCertifiedBounds(double gamma, double residual, double policy_residual,
                        double rho, Summary& summary);
// rho, the rounding bound of one computed backup (n + 4) DBL_EPSILON (max |r|
// + gamma ||V||_inf), from n = `longest_row` (stored outcomes of the longest
// row), max |r| = `largest_reward` (of the expected rewards) and ||V||_inf =
// `largest_value`.
double BackupRoundingBound(int64_t longest_row, double largest_reward,
                           double largest_value, double gamma);

// Fills in what every planner's summary shares, from result.values: the
// greedy policy (when result.policy is empty), the Bellman residual and the
// bounds it gives, the algorithm's name, the seconds since `stopwatch` started
// and the message ("converged in 12 sweeps (last change 0.0004)"). Plan() ends
// with it; so does a planner outside Plan(), so that every summary reads alike.
// `unit_noun` names one iteration ("sweep", "improvement step").
//
// The bounds hold for the values and policy returned, rounding included:
//   value_error_bound = min(b, (||T V - V|| + rho) / (1 - gamma)), b the
//     planner's own bound on ||V - V*|| if it set summary.value_error_bound
//     before the call (value iteration's (gamma c + rho) / (1 - gamma)), and
//     rho the rounding of one computed backup (planning.cc);
//   policy_loss_bound = value_error_bound + (||T_pi V - V|| + rho) / (1 -
//     gamma), pi the policy returned: ||V^pi - V|| <= ||T_pi V - V|| / (1 -
//     gamma), so for an exactly greedy pi this is the textbook 2 eps / (1 -
//     gamma), and it grows by what a tie-broken action gives up.
// A planner that stopped on options.epsilon must have checked that its bound
// holds; the message then says "converged to |V - V*| <= epsilon".
void FinishPlanning(const Mdp& mdp, const PlanningOptions& options,
                    std::string_view algorithm, const Stopwatch& stopwatch,
                    const char* unit_noun, PlanningResult& result);
// FinishPlanning's summary without the model: the name, the seconds, the
// message and, from `residual` = ||T V - V||_inf, the bounds, which
// `set_bounds` sets (by SetCertifiedBounds) unless the values diverged.
void FinishSummary(const PlanningOptions& options, std::string_view algorithm,
                   const Stopwatch& stopwatch, const char* unit_noun,
                   double residual,
                   const std::function<void(Summary&)>& set_bounds,
                   Summary& summary);

}  // namespace internal

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNING_PLANNING_H_
