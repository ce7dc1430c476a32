#ifndef BELLMAN_ALGORITHMS_PLANNING_FINITE_HORIZON_H_
#define BELLMAN_ALGORITHMS_PLANNING_FINITE_HORIZON_H_

#include <cstdint>
#include <string>
#include <vector>

#include "bellman/algorithms/planning/greedy.h"
#include "bellman/algorithms/planning/planning.h"
#include "bellman/algorithms/planning/summary.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// The finite-horizon criterion: maximise E[sum_{t<H} gamma^t r_t + gamma^H
// h(s_H)] over H decisions, h the terminal values. Backward induction is
// exact: V_H = h, and for t = H-1 down to 0
//   V_t(s) = max_a r(s,a) + gamma sum_s' P(s'|s,a) V_{t+1}(s'),
// pi_t(s) the maximising action (ties to the lowest index within
// `tie_tolerance`, as greedy.h rules). Time t has H - t steps to go; with h =
// 0, V_0 is value iteration's H-th iterate from V = 0. gamma may be 1 on any
// model: the sum has H terms. A terminal state's value is 0 at every stage
// (its rows are empty), so its terminal value must be 0 too.
struct FiniteHorizonOptions {
  int horizon = 1;     // H >= 1 decisions
  double gamma = 1.0;  // in [0, 1]
  // h, one per state; empty means 0 everywhere. pymdptoolbox's FiniteHorizon
  // takes the same vector.
  std::vector<double> terminal_values;
  double tie_tolerance = kDefaultTieTolerance;

  // Checks what can be checked without the model.
  bool IsValid(std::string* error) const;
};

// The stage arrays hold (H + 1) x S values and H x S actions; beyond this
// many values (800 MB) a run is refused before it allocates.
inline constexpr int64_t kMaxFiniteHorizonStageValues = 100'000'000;

// Throws InvalidInput when (H + 1) x S passes kMaxFiniteHorizonStageValues:
// every solver over H stages (backward induction, the policy gradient's
// exact references) keeps or computes that many values.
void CheckStageValueCount(int horizon, int num_states);

struct FiniteHorizonResult {
  // stage_values[t] = V_t for t = 0 .. H: V_0 has H steps to go, V_H = h.
  std::vector<std::vector<double>> stage_values;
  // stage_policies[t] = pi_t for t = 0 .. H-1: the decision with H - t steps
  // to go. Terminal states get action 0.
  std::vector<DeterministicPolicy> stage_policies;
  // iterations = H, converged: the answer is exact.
  Summary summary;
};

// Throws InvalidInput for invalid options, terminal values of the wrong
// length, not finite or not 0 on a terminal state, rewards whose H-step sums
// could overflow a double (CheckValueRange), and stages beyond
// kMaxFiniteHorizonStageValues.
FiniteHorizonResult SolveFiniteHorizon(const Mdp& mdp,
                                       const FiniteHorizonOptions& options);

// The registry's finite-horizon planner (algorithms/planners.h): H =
// options.horizon (0, the default, is refused), options.gamma and
// tie_tolerance, h = 0. The result's values and policy are those of stage 0
// (H steps to go), its stage arrays the rest.
PlanningResult PlanFiniteHorizon(const Mdp& mdp,
                                 const PlanningOptions& options);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNING_FINITE_HORIZON_H_
