#ifndef BELLMAN_ALGORITHMS_LP_IRL_H_
#define BELLMAN_ALGORITHMS_LP_IRL_H_

#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/algorithms/planning/greedy.h"
#include "bellman/algorithms/planning/planning.h"
#include "bellman/algorithms/planning/summary.h"
#include "bellman/backends/lp_problem.h"
#include "bellman/backends/lp_solver.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// Inverse reinforcement learning by linear programming (Ng & Russell 2000,
// finite state spaces; the course's section 3.3): given an expert's
// deterministic policy pi, find a reward R(s), one per state, under which pi is
// optimal and every other action is as much worse as possible:
//
//   maximise    sum_s min_{a != pi(s)} (P_pi(s) - P_a(s)) (I - gamma P_pi)^-1 R
//               - l1 ||R||_1
//   subject to  (P_pi(s) - P_a(s)) (I - gamma P_pi)^-1 R >= 0
//                                          for every s and every a != pi(s)
//               |R(s)| <= rmax
//
// The inner min ranges over a != pi(s) (the course's text writes min_a, under
// which every term would be 0). P_pi is the policy's own matrix, row s being
// P(.|s, pi(s)); P_a(s) is row s of action a's. The reward model is the
// paper's: R(s) is received in every state s the agent is in, so that
// V = (I - gamma P_pi)^-1 R. The Mdp stores terminal states with empty rows;
// here they are absorbing (a self-loop under every action, as the course
// skeleton's transition matrices have them), so P is stochastic as the paper's
// theory assumes, a terminal state receives R(s) forever, and it adds no
// constraint (all its rows are equal). docs/irl.md says why this model and
// what it means for re-planning.
//
// Standard form. Columns: R(s) in [-rmax, rmax] (0 on the model's own states
// beyond Mdp::num_shown_states, where nothing of the world is left); m(s) in
// [0, 2 rmax / (1 - gamma)] for every non-terminal s (the inner min). Rows:
// D_a(s) R - m(s) >= 0 for every non-terminal s and a != pi(s), which with m >=
// 0 are also the optimality constraints. With action sets (Mdp, "Action
// sets") a ranges over the actions available in s, and a state with no
// alternative to pi(s) has neither m(s) nor rows: nothing can be preferred to
// the expert's action there. Objective: maximise sum m - l1
// ||R||_1. R = 0 is always feasible, so the optimum is >= 0. Every column gets
// a valid finite bound (V below in [-rmax, rmax] / (1 - gamma)), which gives
// the dual simplex a dual feasible start and makes the weak-duality check of
// SolveIrl finite.
//
// Two formulations of D_a(s) R, the same LP in exact arithmetic:
//  - dense (the course's): the rows D_a(s) = (P_pi(s) - P_a(s))
//    (I - gamma P_pi)^-1, each solved from (I - gamma P_pi)^T x =
//    (P_pi(s) - P_a(s))^T with one sparse LU of the transpose (never an
//    explicit inverse). Each row is dense, so the LP has up to S^2
//    entries (those below 1e-10 of their row's largest are dropped; irl.cc
//    says why). ||R||_1 is t(s) >= |R(s)|, two rows per state.
//  - sparse: value columns V(s) with the equality rows
//    (I - gamma P_pi) V = R, and rows (P_pi(s) - P_a(s)) V - m(s) >= 0 of at
//    most 2 x (outcomes per action) entries: O(S A) entries in all. R is
//    R+ - R-, both in [0, rmax], so ||R||_1 = sum R+ + R- needs no rows.
enum class IrlFormulation { kAutomatic, kDense, kSparse };

// "auto", "dense", "sparse".
const char* IrlFormulationName(IrlFormulation formulation);
// Throws InvalidInput listing the valid names.
IrlFormulation ParseIrlFormulation(std::string_view name);
std::vector<std::string> IrlFormulationNames();

// kAutomatic picks dense up to this many states and sparse above. Measured
// (docs/irl.md, best of 5 to 50 runs, both backends): the two are equal at
// 9 states (0.1 ms), sparse is faster from 16 states on (GLPK 0.3 vs 0.5 ms at
// 4x4, 5 vs 23 ms on the course's 8x8, 70 vs 560 ms at 16x16), and dense
// grows as S^2 LP entries. Dense stays the default only where it costs less
// than a millisecond, so that the course's own formulation is what runs on
// its small examples.
inline constexpr int kIrlDenseStateLimit = 16;

// Advantages (Q(s, pi(s)) - Q(s, a)) above -this x rmax count as the expert
// being optimal, and Q-values within this x rmax of the best as tied when
// re-planning. The
// LP answers are feasible within the backends' 1e-7 (relative), yet the least
// advantage measured over the test suite's lakes is -4e-12; real advantages
// under a recovered R are 3e-3 and larger, or exactly 0 where the LP made
// them tie.
inline constexpr double kIrlTolerance = 1e-8;

struct IrlOptions {
  // In [0, 1): with terminal states absorbing, gamma = 1 makes I - gamma P_pi
  // singular.
  double gamma = 0.9;
  // |R(s)| <= rmax; > 0, and 2 rmax / (1 - gamma), the largest value
  // difference under R, must be a finite double.
  double rmax = 1.0;
  // The weight lambda of ||R||_1; >= 0.
  double l1 = 0.5;
  IrlFormulation formulation = IrlFormulation::kAutomatic;
  // See kIrlTolerance.
  double tolerance = kIrlTolerance;

  bool IsValid(std::string* error) const;
};

// What one IRL solve gives. Fields start as sentinels.
struct IrlResult {
  // R(s) by state; empty unless the LP was solved.
  std::vector<double> reward;
  // The LP's optimum: sum_s min_{a != pi(s)} D_a(s) R - l1 ||R||_1.
  double objective = std::numeric_limits<double>::quiet_NaN();
  // The one used (never kAutomatic).
  IrlFormulation formulation = IrlFormulation::kAutomatic;
  // The backend's answer as it came, primal and duals cleared (their layout
  // is the formulation's).
  LpResult lp;
  std::string lp_backend;
  // ||R||_1, and the states with |R(s)| > tolerance x rmax.
  double reward_l1_norm = std::numeric_limits<double>::quiet_NaN();
  int nonzeros = -1;
  // Checked independently of the LP: pi is evaluated exactly under R in the
  // LP's own model (LpRewardModel below), and min_advantage is the least
  // Q(s, pi(s)) - Q(s, a) over non-terminal s and available a != pi(s)
  // (+infinity when there is no such pair). expert_optimal: min_advantage >=
  // -tolerance x rmax.
  double min_advantage = std::numeric_limits<double>::quiet_NaN();
  bool expert_optimal = false;
  // Building the LP (the dense rows' solves included); summary.seconds is
  // the whole solve, building included. -1 until the LP is built.
  double build_seconds = -1.0;

  // As every algorithm's: algorithm "irl-dense" or "irl-sparse";
  // termination kConverged when solved(), else kFailed; iterations the LP's
  // (the backend's count, -1 where it gives none); message one line, "LP
  // glpk: optimal, objective 0.25, 180 iterations, 0.002 s", or what went
  // wrong in the backend's words. No residual or bound: NaN.
  Summary summary;

  // False when the LP was not optimal, or its optimum failed our check (a
  // primal violation over 1000 x the backend's tolerance, relative to the
  // solution's size, or a gap over 1e-6 relative to the weak-duality bound of
  // the backend's own duals): summary.message says which, in the backend's
  // words.
  bool solved() const { return !reward.empty(); }
};

// One point of IRL's l1 path: the LP objective and ||R||_1 at a weight l1.
struct IrlPathPoint {
  double l1 = 0.0;
  double objective = 0.0;
  double reward_l1_norm = 0.0;
};

// The LP above for `expert` on `mdp`, and where R sits in its columns.
// `formulation` must not be kAutomatic. With `normalised`, the LP of the l1
// threshold instead (IrlL1Threshold): no l1 term, rmax 1, and one row
// ||R||_1 <= 1. Throws InvalidInput for an invalid policy or options, or if
// the dense LP would exceed LpProblem's 2^31 entries.
struct IrlLp {
  LpProblem problem;
  int num_states = 0;
  // R(s) = x[reward_plus + s] - x[reward_minus + s] (no second term when
  // reward_minus is -1).
  int reward_plus = -1;
  int reward_minus = -1;

  std::vector<double> Reward(std::span<const double> x) const;
};
IrlLp BuildIrlLp(const Mdp& mdp, const DeterministicPolicy& expert,
                 const IrlOptions& options, IrlFormulation formulation,
                 bool normalised = false);

// 2 N / (1 - gamma), N the number of non-terminal states: a bound on the
// l1 threshold below (each of the N terms D_a(s) R is at most
// 2 ||V||_inf <= 2 ||R||_1 / (1 - gamma)). For every l1 above it, R = 0 is the
// only optimum.
double IrlCollapseBound(const Mdp& mdp, double gamma);

// Solves the LP with `solver` and checks the answer. An LP that is not
// optimal is not an exception: IrlResult::summary and lp say what the backend
// said, and reward is empty.
//
// Scaling: the LP is homogeneous in rmax (R at rmax c is c times R at rmax 1,
// the objective too; l1 is a ratio of two terms that both scale with R, so it
// does not scale), and above IrlCollapseBound every l1 gives R = 0. SolveIrl
// therefore solves the LP for rmax 1, with l1 capped at twice that bound, and
// scales the answer back: any finite rmax and l1 are solved as accurately as
// rmax 1 and l1 of order 1. The round-off threshold and expert_optimal are
// relative to rmax: min_advantage >= -tolerance x rmax. Throws InvalidInput
// for invalid options, lp_options or policy (wrong length, action out of
// range).
IrlResult SolveIrl(const Mdp& mdp, const DeterministicPolicy& expert,
                   const IrlOptions& options, const LpSolver& solver,
                   const LpOptions& lp_options = {});

// The least l1 at which R = 0 is optimal; for every larger l1 it is the only
// optimum. The objective is positively homogeneous in R, so R = 0 is optimal
// iff sum_s min_a D_a(s) R <= l1 ||R||_1 for every feasible R: the threshold
// is max { sum_s m(s) : ||R||_1 <= 1, the same rows }, one more LP
// (independent of rmax and l1).
struct IrlThreshold {
  double l1 = std::numeric_limits<double>::quiet_NaN();
  // As IrlResult's: the LP's brief report, or what went wrong.
  std::string message = "not solved yet";
  LpResult lp;  // primal and duals cleared

  bool found() const { return !std::isnan(l1); }
};
IrlThreshold IrlL1Threshold(const Mdp& mdp, const DeterministicPolicy& expert,
                            const IrlOptions& options, const LpSolver& solver,
                            const LpOptions& lp_options = {});

// `reward` with |R(s)| <= tolerance x rmax, the threshold `nonzeros` counts
// by, set to 0: the simplex's round-off (1e-14), which a picture or a table
// would show as -0.000.
std::vector<double> WithoutRoundOff(std::span<const double> reward,
                                    const IrlOptions& options);

// The course's re-run: the world's transitions and terminal states with the
// reward R(s') paid on arrival in s' (r(s,a,s') = R(s')), as the course
// skeleton re-runs value iteration on a recovered reward. A terminal state's
// R is paid once, on entering it.
Mdp RewardOnArrivalModel(const Mdp& mdp, std::span<const double> reward);

// The LP's own model as an Mdp: R(s) in every state s the agent is in, terminal
// states absorbing with R paid forever. It keeps the terminal states terminal
// (so policies compare over the same states) by paying the absorbing tail
// gamma R(s') / (1 - gamma) on entering a terminal s':
// r(s,a,s') = R(s) + [s' terminal] gamma R(s') / (1 - gamma). Every Q-value of
// a non-terminal state is that of the absorbing model. gamma in [0, 1).
Mdp LpRewardModel(const Mdp& mdp, std::span<const double> reward, double gamma);

// Re-planning on a recovered reward in one model: policy iteration, whose
// evaluations are exact, so the values are V* to rounding at any gamma (value
// iteration to a change of 1e-11 took 10^7 sweeps near gamma = 1 and still
// stopped short; the course's 1e-3 leaves errors of 1e-2, far above the
// Q-gaps that decide agreement), then the greedy policy of those values
// with ties within `tolerance` to the lowest action; and the expert's
// agreement with the new policy:
// exact (same action) and within ties (the expert's action is among the
// greedy ones of the new values), over non-terminal states.
struct Replanning {
  PlanningResult plan;
  PolicyAgreement agreement;
};
Replanning Replan(const Mdp& model, const DeterministicPolicy& expert,
                  double gamma, double tolerance);

// Both re-runs the course text asks about, on `mdp`'s transitions. They plan
// on reward / options.rmax, which changes no policy and no agreement (both are
// invariant to a positive scale of the reward) and keeps the tie tolerance
// meaningful for any rmax: the plans' values are in units of
// rmax.
struct IrlReplanning {
  Replanning course_rerun;  // RewardOnArrivalModel
  Replanning lp_model;      // LpRewardModel
};
IrlReplanning ReplanOnReward(const Mdp& mdp, const DeterministicPolicy& expert,
                             std::span<const double> reward,
                             const IrlOptions& options);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_LP_IRL_H_
