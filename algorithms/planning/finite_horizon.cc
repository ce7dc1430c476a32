#include "bellman/algorithms/planning/finite_horizon.h"

#include <cmath>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

constexpr char kAlgorithmName[] = "finite-horizon";

void CheckTerminalValues(const Mdp& mdp, const std::vector<double>& h) {
  if (h.empty()) return;
  if (h.size() != static_cast<size_t>(mdp.num_states())) {
    throw InvalidInput(internal::StrFormat(
        "the terminal values have %zu entries, expected one per state (%d)",
        h.size(), mdp.num_states()));
  }
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (!std::isfinite(h[s]) || std::abs(h[s]) > kLargestValue / 2) {
      throw InvalidInput("the terminal value of state " + mdp.state_name(s) +
                         " is " + internal::FormatNumber(h[s]) +
                         ": it must be a finite number of magnitude at most " +
                         internal::FormatNumber(kLargestValue / 2));
    }
    if (mdp.is_terminal(s) && h[s] != 0.0) {
      throw InvalidInput("the terminal value of state " + mdp.state_name(s) +
                         " is " + internal::FormatNumber(h[s]) +
                         ", but it is a terminal state, whose value is 0");
    }
  }
}

}  // namespace

bool FiniteHorizonOptions::IsValid(std::string* error) const {
  if (horizon < 1) {
    *error =
        internal::StrFormat("the horizon must be at least 1, got %d", horizon);
    return false;
  }
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    *error = "gamma must be in [0, 1], got " + internal::FormatNumber(gamma);
    return false;
  }
  if (!(tie_tolerance >= 0.0) || !std::isfinite(tie_tolerance)) {
    *error = "tie tolerance must be a number >= 0, got " +
             internal::FormatNumber(tie_tolerance);
    return false;
  }
  return true;
}

void CheckStageValueCount(int horizon, int num_states) {
  const int64_t values = (static_cast<int64_t>(horizon) + 1) * num_states;
  if (values > kMaxFiniteHorizonStageValues) {
    throw InvalidInput(internal::StrFormat(
        "a horizon of %d on %d states makes %lld stage values, more than the "
        "%lld allowed: lower the horizon",
        horizon, num_states, static_cast<long long>(values),
        static_cast<long long>(kMaxFiniteHorizonStageValues)));
  }
}

FiniteHorizonResult SolveFiniteHorizon(const Mdp& mdp,
                                       const FiniteHorizonOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  CheckTerminalValues(mdp, options.terminal_values);
  const int S = mdp.num_states();
  const int H = options.horizon;
  CheckStageValueCount(H, S);
  // With the terminal values at most kLargestValue / 2, no stage can
  // overflow: nothing is checked inside the loop.
  CheckValueRange(mdp, options.gamma, H);
  const Stopwatch stopwatch;
  const internal::CsrView model(mdp);
  const double gamma = options.gamma;
  FiniteHorizonResult result;
  result.stage_values.resize(H + 1);
  result.stage_policies.resize(H);
  result.stage_values[H] = options.terminal_values.empty()
                               ? std::vector<double>(S, 0.0)
                               : options.terminal_values;
  Summary& summary = result.summary;
  summary.algorithm = kAlgorithmName;
  summary.termination = Termination::kConverged;
  summary.iterations = 0;
  for (int t = H - 1; t >= 0; --t) {
    const double* later = result.stage_values[t + 1].data();
    std::vector<double>& v = result.stage_values[t];
    DeterministicPolicy& policy = result.stage_policies[t];
    v.resize(S);
    policy.assign(S, 0);
    for (int s = 0; s < S; ++s) {
      double best = model.ActionValue(s, later, gamma);
      for (int a = 1; a < model.num_actions; ++a) {
        const double q = model.ActionValue(model.row(s, a), later, gamma);
        if (q > best + options.tie_tolerance) {
          best = q;
          policy[s] = a;
        }
      }
      v[s] = best;
    }
    ++summary.iterations;
  }
  summary.seconds = stopwatch.Seconds();
  summary.message = "exact after " +
                    internal::Counted(summary.iterations, "stage") +
                    " of backward induction";
  return result;
}

PlanningResult PlanFiniteHorizon(const Mdp& mdp,
                                 const PlanningOptions& options) {
  if (options.horizon < 1) {
    throw InvalidInput(internal::StrFormat(
        "the finite-horizon planner needs a horizon of at least 1, got %d",
        options.horizon));
  }
  FiniteHorizonOptions finite;
  finite.horizon = options.horizon;
  finite.gamma = options.gamma;
  finite.tie_tolerance = options.tie_tolerance;
  FiniteHorizonResult solved = SolveFiniteHorizon(mdp, finite);
  PlanningResult result;
  result.values = solved.stage_values.front();
  result.policy = solved.stage_policies.front();
  result.summary = std::move(solved.summary);
  result.stage_values = std::move(solved.stage_values);
  result.stage_policies = std::move(solved.stage_policies);
  return result;
}

}  // namespace bellman
