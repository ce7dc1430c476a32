#include "bellman/algorithms/lp/lp_planning.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/algorithms/planning/greedy.h"
#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {

LpProblem BuildOptimalValueLp(const Mdp& mdp, double gamma,
                              LpValueBound bound) {
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw InvalidInput("gamma must be in [0, 1], got " +
                       internal::FormatNumber(gamma));
  }
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  double lowest_reward = 0.0;
  for (const double r : mdp.rewards())
    lowest_reward = std::min(lowest_reward, r);
  const double lower = gamma < 1.0 && bound == LpValueBound::kLowest
                           ? lowest_reward / (1.0 - gamma)
                           : -LpProblem::kInfinity;
  LpProblem lp(LpSense::kMinimize);
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) {
      lp.AddColumn(0.0, 0.0, 0.0);
    } else {
      lp.AddColumn(lower, LpProblem::kInfinity, 1.0);
    }
  }
  std::vector<LpTerm> terms;
  for (int a = 0; a < model.num_actions; ++a) {
    for (int s = 0; s < S; ++s) {
      if (mdp.is_terminal(s) || !mdp.is_available(s, a)) continue;
      const int64_t row = model.row(s, a);
      terms.assign(1, LpTerm{s, 1.0});
      for (int32_t k = model.offsets[row]; k < model.offsets[row + 1]; ++k) {
        const int next = model.next_states[k];
        if (mdp.is_terminal(next)) continue;
        // A self-loop repeats column s; LpProblem sums it into 1 - gamma p.
        terms.push_back({next, -gamma * model.probabilities[k]});
      }
      lp.AddRow(model.expected_rewards[row], LpProblem::kInfinity, terms);
    }
  }
  return lp;
}

LpBasis PolicyBasis(const Mdp& mdp, const DeterministicPolicy& policy) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  LpBasis basis;
  basis.columns.resize(S);
  for (int s = 0; s < S; ++s) {
    basis.columns[s] =
        mdp.is_terminal(s) ? LpBasisStatus::kAtLower : LpBasisStatus::kBasic;
  }
  // Rows are numbered as BuildOptimalValueLp adds them: action-major over the
  // available pairs of the non-terminal states.
  for (int a = 0; a < A; ++a) {
    for (int s = 0; s < S; ++s) {
      if (mdp.is_terminal(s) || !mdp.is_available(s, a)) continue;
      basis.rows.push_back(policy[s] == a ? LpBasisStatus::kAtLower
                                          : LpBasisStatus::kBasic);
    }
  }
  return basis;
}

namespace {

// The policy the LP starts from: greedy in value iteration's values after at
// most kLpStartSweeps sweeps, or fewer if they settle first. A sweep costs
// about what one simplex pivot does on these LPs, or less (one pass over the
// transitions against a factorisation update), and after a few hundred sweeps
// the greedy policy is optimal in all but a few states, so the simplex has
// little left to do; an optimal start is optimal at once. Whatever the
// policy, its basis is dual feasible, so the start costs the answer nothing.
DeterministicPolicy StartingPolicy(const Mdp& mdp,
                                   const PlanningOptions& options) {
  PlanningOptions sweeps;
  sweeps.algorithm = PlanningAlgorithm::kValueIteration;
  sweeps.gamma = options.gamma;
  sweeps.threads = options.threads;
  sweeps.tie_tolerance = options.tie_tolerance;
  sweeps.max_iterations = kLpStartSweeps;
  // Relative to the rewards, so that any magnitude settles alike; the least
  // positive double keeps a model of zero rewards valid.
  double largest_reward = 0.0;
  for (const double r : mdp.rewards()) {
    largest_reward = std::max(largest_reward, std::abs(r));
  }
  sweeps.tolerance = std::max(kLpStartTolerance * largest_reward,
                              std::numeric_limits<double>::denorm_min());
  return Plan(mdp, sweeps).policy;
}

}  // namespace

PlanningResult PlanByLinearProgram(const Mdp& mdp,
                                   const PlanningOptions& options,
                                   const LpSolver& solver,
                                   const LpOptions& lp_options,
                                   LpResult* lp_result) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  if (!lp_options.IsValid(&error)) throw InvalidInput(error);
  CheckDiscount(mdp, options.gamma);
  const Stopwatch stopwatch;
  std::optional<LpBasis> start;
  if (solver.capabilities(lp_options.method).warm_starts) {
    const DeterministicPolicy policy = StartingPolicy(mdp, options);
    // Value iteration that diverged (gamma = 1) leaves no policy to start
    // from; the backend starts on its own.
    if (policy.size() == static_cast<size_t>(mdp.num_states())) {
      start = PolicyBasis(mdp, policy);
    }
  }
  LpResult lp = solver.Solve(
      BuildOptimalValueLp(mdp, options.gamma,
                          start ? LpValueBound::kNone : LpValueBound::kLowest),
      lp_options, start ? &*start : nullptr);

  PlanningResult result;
  Summary& summary = result.summary;
  summary.algorithm = PlanningAlgorithmName(PlanningAlgorithm::kLinearProgram);
  summary.iterations = lp.iterations;
  const std::string backend = "LP " + solver.name();
  // Set to kConverged below once the answer has passed every check.
  summary.termination = Termination::kFailed;
  if (!lp.optimal()) {
    summary.message =
        backend + ": " + LpStatusName(lp.status) + ": " + lp.message;
  } else {
    // The residual and the ties are judged relative to the problem's own
    // magnitude, as the LP was solved, so that rewards of 1e-300 are held to
    // the same standard as rewards of 1.
    double largest = 0.0;
    for (const double v : lp.primal) largest = std::max(largest, std::abs(v));
    for (const double r : mdp.rewards()) {
      largest = std::max(largest, std::abs(r));
    }
    GreedyPolicyAndResidual greedy = GreedyPolicyWithResidual(
        mdp, lp.primal, options.gamma,
        std::ldexp(options.tie_tolerance, -LpScalingExponent(largest)));
    const double acceptable = kLpPlanningResidualFactor *
                              lp_options.primal_feasibility_tolerance * largest;
    summary.bellman_residual = greedy.residual;
    if (!(greedy.residual <= acceptable)) {
      summary.message = internal::StrFormat(
          "%s reported an optimum whose values miss the Bellman equation by "
          "%s (more than its tolerance allows, %s): %s",
          backend.c_str(), internal::FormatNumber(greedy.residual).c_str(),
          internal::FormatNumber(acceptable).c_str(), lp.message.c_str());
    } else {
      result.values = lp.primal;
      result.policy = std::move(greedy.policy);
      summary.termination = Termination::kConverged;
      internal::SetCertifiedBounds(mdp, result.values, result.policy,
                                   options.gamma, greedy.residual, summary);
      summary.message =
          internal::StrFormat("%s: optimal in %d simplex iterations",
                              backend.c_str(), lp.iterations);
      // CLP's "optimal for the scaled problem only" is worth passing on.
      if (lp.call_status != LpCallStatus::kOk) {
        summary.message += " (" + lp.message + ")";
      }
    }
  }
  summary.seconds = stopwatch.Seconds();
  if (lp_result != nullptr) *lp_result = std::move(lp);
  return result;
}

}  // namespace bellman
