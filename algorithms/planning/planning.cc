#include "bellman/algorithms/planning/planning.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/algorithms/planning/inexact_policy_iteration.h"
#include "bellman/algorithms/planning/iteration_settings.h"
#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/algorithms/planning/sweeps.h"
#include "bellman/algorithms/planning/threads.h"
#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/name_table.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

constexpr auto kAlgorithmNames = MakeNameTable<PlanningAlgorithm>(
    "algorithm",
    {{PlanningAlgorithm::kValueIteration, "value-iteration"},
     {PlanningAlgorithm::kGaussSeidel, "gauss-seidel"},
     {PlanningAlgorithm::kPolicyIteration, "policy-iteration"},
     {PlanningAlgorithm::kModifiedPolicyIteration, "modified-policy-iteration"},
     {PlanningAlgorithm::kInexactPolicyIteration, "inexact-policy-iteration"},
     {PlanningAlgorithm::kLinearProgram, "lp"}});

// Policy iteration's evaluation step: sparse LU on small models, where it is
// exact and fast; BiCGSTAB from the previous values on large ones, where LU's
// fill-in makes it several times slower (measured on random lakes; see
// bench/README.md).
constexpr int kLuStateLimit = 5000;

EvaluationResult EvaluatePolicy(const Mdp& mdp,
                                const DeterministicPolicy& policy, double gamma,
                                const std::vector<double>& previous,
                                int threads,
                                const std::function<void()>& poll) {
  if (mdp.num_states() <= kLuStateLimit) {
    return EvaluatePolicyExact(mdp, policy, gamma);
  }
  return EvaluatePolicyKrylov(mdp, policy, gamma, previous, threads, poll);
}

// Ends iteration `iteration`: its change in the summary and to the callback.
void RecordChange(const PlanningOptions& options, int iteration, double change,
                  Summary& summary) {
  summary.iterations = iteration;
  summary.last_change = change;
  summary.change_history.push_back(change);
  if (options.on_iteration) options.on_iteration(iteration, change);
}

// Bounds the rounding error of one computed backup max_a Q(s, a) (and of its
// difference with V(s)): a sum of n products is off by at most n u times the
// sum of their magnitudes (u = DBL_EPSILON / 2, Higham's gamma_n), and the
// product by gamma, the reward's addition and the difference add three
// roundings more. Twice that, (n + 4) DBL_EPSILON (max |r| + gamma ||V||), is
// what the certified bounds add to the computed residuals and changes.
class BackupRounding {
 public:
  explicit BackupRounding(const internal::CsrView& model) {
    const int64_t rows =
        static_cast<int64_t>(model.num_states) * model.num_actions;
    for (int64_t row = 0; row < rows; ++row) {
      longest_row_ =
          std::max(longest_row_, model.offsets[row + 1] - model.offsets[row]);
      largest_reward_ =
          std::max(largest_reward_, std::abs(model.expected_rewards[row]));
    }
  }

  double Of(std::span<const double> v, double gamma) const {
    double largest_value = 0.0;
    for (const double x : v)
      largest_value = std::max(largest_value, std::abs(x));
    return internal::BackupRoundingBound(longest_row_, largest_reward_,
                                         largest_value, gamma);
  }

 private:
  int32_t longest_row_ = 0;
  double largest_reward_ = 0.0;
};

PlanningResult ValueIteration(const Mdp& mdp, const PlanningOptions& options) {
  const Stopwatch stopwatch;
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  const double gamma = options.gamma;
  const bool in_place = options.algorithm == PlanningAlgorithm::kGaussSeidel;
  PlanningResult result;
  std::vector<double> v(S, 0.0);
  std::vector<double> next(in_place ? 0 : S, 0.0);
  const std::optional<internal::GaussSeidelOrder> order =
      in_place ? std::optional(internal::GaussSeidelOrder(model))
               : std::nullopt;
  const BackupRounding rounding(model);
  // ||V_k - V*|| after a sweep that changed V by `change` (planning.h).
  const auto sweep_bound = [&](double change, const std::vector<double>& v_k) {
    return (gamma * change + rounding.Of(v_k, gamma)) / (1.0 - gamma);
  };
  Summary& summary = result.summary;
  summary.termination = Termination::kIterationLimit;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    // A value that overflows makes its change infinite, or NaN once it meets
    // another infinity, and the max keeps either.
    double change = 0.0;
    if (in_place) {
      change = internal::GaussSeidelSweep(model, *order, gamma, options.threads,
                                          v.data());
    } else {
      change = internal::OptimalSweep(model, v.data(), gamma, options.threads,
                                      next.data());
      v.swap(next);
    }
    RecordChange(options, iteration, change, summary);
    if (!std::isfinite(change)) {
      summary.termination = Termination::kDiverged;
      break;
    }
    // The rounding term needs a pass over v: only once the rest passes.
    if (options.epsilon > 0.0
            ? gamma * change / (1.0 - gamma) <= options.epsilon &&
                  sweep_bound(change, v) <= options.epsilon
            : change < options.tolerance) {
      summary.termination = Termination::kConverged;
      break;
    }
  }
  if (summary.iterations >= 1 && gamma < 1.0 &&
      summary.termination != Termination::kDiverged) {
    summary.value_error_bound = sweep_bound(summary.last_change, v);
  }
  result.values = std::move(v);
  internal::FinishPlanning(mdp, options,
                           PlanningAlgorithmName(options.algorithm), stopwatch,
                           "sweep", result);
  return result;
}

// The first available action everywhere; at gamma = 1, where that policy may
// loop for ever (its evaluation then has no solution), ProperPolicy's instead.
// From a proper policy every improvement stays proper on a stochastic shortest
// path (Bertsekas & Tsitsiklis 1991, Prop. 2).
DeterministicPolicy DefaultInitialPolicy(const Mdp& mdp, double gamma) {
  DeterministicPolicy first_actions = FirstAvailableActions(mdp);
  if (gamma < 1.0 || PolicyTerminates(mdp, [&](int s, int a) {
        return a == first_actions[s];
      })) {
    return first_actions;
  }
  return ProperPolicy(mdp);
}

// Modified and inexact policy iteration evaluate greedy policies only in
// part, and a greedy policy of values still far from V* can be improper: on
// a stochastic shortest path their convergence from V = 0 is not assured,
// so gamma = 1 is theirs only where every policy terminates (T is then a
// contraction in a weighted norm, Bertsekas & Tsitsiklis 1996, Prop. 2.2).
void CheckPartialEvaluationDiscount(const Mdp& mdp, double gamma,
                                    PlanningAlgorithm algorithm) {
  if (gamma < 1.0 || EveryPolicyTerminates(mdp)) return;
  throw InvalidInput(internal::StrFormat(
      "%s at gamma = 1 needs every policy to reach a terminal state, which "
      "this model's do not; use value-iteration, gauss-seidel, "
      "policy-iteration or lp",
      PlanningAlgorithmName(algorithm)));
}

PlanningResult PolicyIteration(const Mdp& mdp, const PlanningOptions& options) {
  const Stopwatch stopwatch;
  const internal::CsrView model(mdp);
  const double gamma = options.gamma;
  DeterministicPolicy policy = options.initial_policy;
  if (policy.empty()) policy = DefaultInitialPolicy(mdp, gamma);
  PlanningResult result;
  Summary& summary = result.summary;
  summary.termination = Termination::kIterationLimit;
  std::vector<double> previous;
  DeterministicPolicy improved;
  const BackupRounding rounding(model);
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    EvaluationResult evaluated =
        EvaluatePolicy(mdp, policy, gamma, previous, options.threads,
                       internal::PollDuring(options.on_iteration, iteration));
    if (!evaluated.summary.answered()) {
      summary.iterations = iteration;
      summary.termination = evaluated.summary.termination;
      previous = std::move(evaluated.values);
      break;
    }
    std::vector<double> v = std::move(evaluated.values);
    double change = 0.0;
    for (size_t s = 0; s < previous.size(); ++s) {
      change = std::max(change, std::abs(v[s] - previous[s]));
    }
    // A switch must improve the true Q^pi, not only the computed one: the
    // computed gap Q(s,a) - Q(s,pi(s)) is off by at most 2 gamma delta + 2
    // rho, delta bounding |V - V^pi| (planning.h). Above the tie tolerance
    // (an evaluation too inexact to tell) the tolerance decides, as before.
    const double rho = rounding.Of(v, gamma);
    const double threshold =
        gamma < 1.0
            ? std::min(
                  options.tie_tolerance,
                  2.0 * gamma *
                          (PolicyBellmanResidual(mdp, policy, v, gamma) + rho) /
                          (1.0 - gamma) +
                      2.0 * rho)
            : options.tie_tolerance;
    improved = policy;
    const internal::GreedyStepResult step = internal::GreedySweep(
        model, v.data(), gamma, threshold, /*keep_current=*/true,
        options.threads, improved.data(), /*chosen_values=*/nullptr);
    const bool switched = step.switched > 0;
    const double residual = step.residual;
    if (previous.empty()) {
      // The first step has no values before it to change from.
      summary.iterations = iteration;
      if (options.on_iteration) {
        options.on_iteration(iteration,
                             std::numeric_limits<double>::quiet_NaN());
      }
    } else {
      RecordChange(options, iteration, change, summary);
    }
    previous = std::move(v);
    const bool within_epsilon =
        options.epsilon > 0.0 &&
        (residual + rho) / (1.0 - gamma) <= options.epsilon;
    if (within_epsilon || (!switched && options.epsilon == 0.0)) {
      summary.termination = Termination::kConverged;
      break;
    }
    if (!switched) {
      summary.termination = Termination::kStalled;
      break;
    }
    policy.swap(improved);
  }
  // On the iteration limit `policy` has been improved once more than `previous`
  // measures; evaluate it so values and policy belong together.
  if (summary.termination == Termination::kIterationLimit) {
    EvaluationResult evaluated = EvaluatePolicy(
        mdp, policy, gamma, previous, options.threads,
        internal::PollDuring(options.on_iteration, options.max_iterations));
    summary.termination = evaluated.summary.answered()
                              ? Termination::kIterationLimit
                              : evaluated.summary.termination;
    result.values = std::move(evaluated.values);
  } else {
    result.values = std::move(previous);
  }
  result.policy = std::move(policy);
  internal::FinishPlanning(mdp, options,
                           PlanningAlgorithmName(options.algorithm), stopwatch,
                           "improvement step", result);
  return result;
}

PlanningResult ModifiedPolicyIteration(const Mdp& mdp,
                                       const PlanningOptions& options) {
  const Stopwatch stopwatch;
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  const double gamma = options.gamma;
  std::vector<double> v(S, 0.0), next(S, 0.0);
  DeterministicPolicy policy = FirstAvailableActions(mdp);
  const BackupRounding rounding(model);
  PlanningResult result;
  Summary& summary = result.summary;
  summary.termination = Termination::kIterationLimit;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    // Greedy step: next = T v, a policy achieving it, and ||T v - v||. The
    // value and the residual are the true max_a Q, so that the stopping test
    // holds for v; the current action stays where it attains the max (a tie
    // tolerance of 0), so exact ties do not churn the policy. (A switch only
    // beyond the tie tolerance would make next a tie-broken value up to that
    // tolerance below T v: the residual then understates the true one, and
    // T_pi's sweeps chase near-tied actions back and forth without
    // converging.)
    const double residual =
        internal::GreedySweep(model, v.data(), gamma, /*tie_tolerance=*/0.0,
                              /*keep_current=*/true, options.threads,
                              policy.data(), next.data())
            .residual;
    RecordChange(options, iteration, residual, summary);
    // The sweeps of T_pi between greedy steps overflow into this residual.
    if (!std::isfinite(residual)) {
      summary.termination = Termination::kDiverged;
      break;
    }
    if (options.epsilon > 0.0
            ? residual / (1.0 - gamma) <= options.epsilon &&
                  (residual + rounding.Of(v, gamma)) / (1.0 - gamma) <=
                      options.epsilon
            : residual < options.tolerance) {
      summary.termination = Termination::kConverged;
      break;
    }
    v.swap(next);
    for (int sweep = 1; sweep < options.evaluation_sweeps; ++sweep) {
      internal::PolicySweep(model, policy.data(), v.data(), gamma,
                            options.threads, next.data());
      v.swap(next);
    }
  }
  result.values = std::move(v);
  internal::FinishPlanning(mdp, options,
                           PlanningAlgorithmName(options.algorithm), stopwatch,
                           "improvement step", result);
  return result;
}

}  // namespace

namespace internal {

double CertifiedValueBound(const Mdp& mdp, const std::vector<double>& values,
                           double gamma, double residual) {
  if (!(gamma < 1.0)) return std::numeric_limits<double>::infinity();
  return (residual + BackupRounding(internal::CsrView(mdp)).Of(values, gamma)) /
         (1.0 - gamma);
}

double BackupRoundingBound(int64_t longest_row, double largest_reward,
                           double largest_value, double gamma) {
  return (static_cast<double>(longest_row) + 4.0) *
         std::numeric_limits<double>::epsilon() *
         (largest_reward + gamma * largest_value);
}

void SetCertifiedBounds(double gamma, double residual, double policy_residual,
                        double rho, Summary& summary) {
  const double planner_bound = summary.value_error_bound;
  summary.value_error_bound = std::numeric_limits<double>::quiet_NaN();
  summary.policy_loss_bound = std::numeric_limits<double>::quiet_NaN();
  if (!(gamma < 1.0)) return;
  const double residual_bound = (residual + rho) / (1.0 - gamma);
  // std::min would keep a NaN first argument.
  summary.value_error_bound =
      planner_bound < residual_bound ? planner_bound : residual_bound;
  summary.policy_loss_bound =
      summary.value_error_bound + (policy_residual + rho) / (1.0 - gamma);
}

void SetCertifiedBounds(const Mdp& mdp, const std::vector<double>& values,
                        const DeterministicPolicy& policy, double gamma,
                        double residual, Summary& summary) {
  if (!(gamma < 1.0)) {
    SetCertifiedBounds(gamma, residual, 0.0, 0.0, summary);
    return;
  }
  SetCertifiedBounds(
      gamma, residual, PolicyBellmanResidual(mdp, policy, values, gamma),
      BackupRounding(internal::CsrView(mdp)).Of(values, gamma), summary);
}

void FinishPlanning(const Mdp& mdp, const PlanningOptions& options,
                    std::string_view algorithm, const Stopwatch& stopwatch,
                    const char* unit_noun, PlanningResult& result) {
  GreedyPolicyAndResidual greedy =
      GreedyPolicyWithResidual(mdp, result.values, options.gamma,
                               options.tie_tolerance, options.threads);
  // Policy iteration returns the policy it evaluated: on a tie it kept its
  // action, which the greedy rule might not (both are optimal).
  if (result.policy.empty()) result.policy = std::move(greedy.policy);
  FinishSummary(
      options, algorithm, stopwatch, unit_noun, greedy.residual,
      [&](Summary& summary) {
        SetCertifiedBounds(mdp, result.values, result.policy, options.gamma,
                           greedy.residual, summary);
      },
      result.summary);
  // At gamma = 1 a greedy policy of values still far from V* can loop for
  // ever (worth -infinity); it cannot once the residual is below the least
  // loss per step of an end component, which no tolerance promises.
  if (options.gamma == 1.0 && result.summary.answered() &&
      !PolicyTerminates(mdp,
                        [&](int s, int a) { return result.policy[s] == a; })) {
    result.summary.message +=
        "; the policy returned does not reach a terminal state from every "
        "state: lower the tolerance";
  }
}

void FinishSummary(const PlanningOptions& options, std::string_view algorithm,
                   const Stopwatch& stopwatch, const char* unit_noun,
                   double residual,
                   const std::function<void(Summary&)>& set_bounds,
                   Summary& summary) {
  // The planner's own bound, if it set one; replaced by the min below.
  const double planner_bound = summary.value_error_bound;
  summary.value_error_bound = std::numeric_limits<double>::quiet_NaN();
  summary.algorithm = algorithm;
  summary.seconds = stopwatch.Seconds();
  if (summary.termination == Termination::kDiverged) {
    summary.message = DivergedMessage(
        "values", internal::Counted(summary.iterations, unit_noun),
        kRewardsOverflow);
    return;
  }
  summary.bellman_residual = residual;
  summary.value_error_bound = planner_bound;
  set_bounds(summary);
  if (summary.termination == Termination::kStalled) {
    summary.message = "NOT CONVERGED: after " +
                      internal::Counted(summary.iterations, unit_noun) +
                      " no switch is certain to improve, and the certified "
                      "|V - V*| <= " +
                      internal::FormatNumber(summary.value_error_bound) +
                      " is above epsilon " +
                      internal::FormatNumber(options.epsilon);
  } else if (summary.converged() && options.epsilon > 0.0) {
    summary.message =
        "converged to |V - V*| <= " + internal::FormatNumber(options.epsilon) +
        " in " + internal::Counted(summary.iterations, unit_noun);
  } else if (summary.converged()) {
    summary.message =
        "converged in " + internal::Counted(summary.iterations, unit_noun);
  } else {
    summary.message = "NOT CONVERGED: stopped at the limit of " +
                      internal::Counted(summary.iterations, unit_noun);
  }
  if (!std::isnan(summary.last_change)) {
    summary.message +=
        internal::StrFormat(" (last change %.3g)", summary.last_change);
  }
}

}  // namespace internal

const char* PlanningAlgorithmName(PlanningAlgorithm algorithm) {
  return kAlgorithmNames.Name(algorithm);
}

std::vector<std::string> PlanningAlgorithmNames() {
  return kAlgorithmNames.Names();
}

PlanningAlgorithm ParsePlanningAlgorithm(std::string_view name) {
  return kAlgorithmNames.Parse(name);
}

bool PlanningOptions::IsValid(std::string* error) const {
  if (!IterationSettingsAreValid(gamma, tolerance, max_iterations, error)) {
    return false;
  }
  if (evaluation_sweeps < 1) {
    *error = internal::StrFormat("evaluation sweeps must be at least 1, got %d",
                                 evaluation_sweeps);
    return false;
  }
  if (!(epsilon >= 0.0) || !std::isfinite(epsilon)) {
    *error = "epsilon must be a number >= 0 (0: off), got " +
             internal::FormatNumber(epsilon);
    return false;
  }
  if (epsilon > 0.0 && gamma >= 1.0) {
    *error = "epsilon needs gamma < 1: at gamma 1 no residual bounds |V - V*|";
    return false;
  }
  if (!(tie_tolerance >= 0.0) || !std::isfinite(tie_tolerance)) {
    *error = "tie tolerance must be a number >= 0, got " +
             internal::FormatNumber(tie_tolerance);
    return false;
  }
  return ThreadSettingIsValid(threads, error);
}

PlanningResult Plan(const Mdp& mdp, const PlanningOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  CheckDiscount(mdp, options.gamma);
  if (!options.initial_policy.empty())
    ValidatePolicy(mdp, options.initial_policy);
  switch (options.algorithm) {
    case PlanningAlgorithm::kValueIteration:
    case PlanningAlgorithm::kGaussSeidel:
      return ValueIteration(mdp, options);
    case PlanningAlgorithm::kPolicyIteration:
      return PolicyIteration(mdp, options);
    case PlanningAlgorithm::kModifiedPolicyIteration:
      CheckPartialEvaluationDiscount(mdp, options.gamma, options.algorithm);
      return ModifiedPolicyIteration(mdp, options);
    case PlanningAlgorithm::kInexactPolicyIteration:
      CheckPartialEvaluationDiscount(mdp, options.gamma, options.algorithm);
      return internal::InexactPolicyIteration(mdp, options);
    case PlanningAlgorithm::kLinearProgram:
      throw InvalidInput(
          "the lp algorithm needs an LP backend: use PlanByLinearProgram");
  }
  throw InvalidInput("unknown planning algorithm");
}

}  // namespace bellman
