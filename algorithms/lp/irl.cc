#include "bellman/algorithms/lp/irl.h"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <utility>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/name_table.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"

namespace bellman {
namespace {

// |R(s)| at or below tolerance x rmax is the simplex's round-off, not a
// reward: `nonzeros` does not count it, and WithoutRoundOff shows it as 0.
bool IsRoundOff(double r, const IrlOptions& options) {
  return std::abs(r) <= options.tolerance * options.rmax;
}

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

constexpr auto kFormulationNames = MakeNameTable<IrlFormulation>(
    "IRL formulation", {{IrlFormulation::kAutomatic, "auto"},
                        {IrlFormulation::kDense, "dense"},
                        {IrlFormulation::kSparse, "sparse"}});

// Entries of a dense row below this fraction of its largest are dropped. They
// are cancellation noise of the solve (a row is the difference of two rows of
// (I - gamma P_pi)^-1) or states far down the chain; kept, their magnitudes,
// spread over 14 orders, defeat CLP's scaling (on a 16x16 lake it stopped 6%
// below the optimum: "scaled problem optimal, unscaled problem has dual
// infeasibilities"). Dropping them moves D_a(s) R by at most
// S x 1e-10 x rmax x the row's largest entry; the measured effect on the
// objective is 1e-10 relative (16x16 lake), far below the 1e-7 we promise.
constexpr double kDenseDropTolerance = 1e-10;

// A probability carries the round-off of its row's normalisation, a few ulps
// of 1: Gymnasium's slip of 1/3 is 0.3333333333333333 for the intended move
// and (1 - 1/3) / 2 = 0.33333333333333337 for each side. Two actions that
// reach a state with the same chance then differ by 5.6e-17 instead of 0, and
// through (I - gamma P_pi)^-1 that noise becomes constraints of their own
// (GLPK returned an "optimum" 20 away from its own dual bound). A difference
// this small is no information about the model: it is 0.
constexpr double kProbabilityRoundOff =
    8 * std::numeric_limits<double>::epsilon();

// Right-hand sides solved per call in the dense formulation: enough to amortise
// the LU's triangular sweeps, few enough that S x kBatch doubles stay small.
constexpr int kBatch = 256;

// P(.|s, a) of the absorbing model: a terminal state's row is its self-loop.
template <typename F>
void ForEachOutcome(const Mdp& mdp, const internal::CsrView& model, int s,
                    int a, F f) {
  if (mdp.is_terminal(s)) {
    f(s, 1.0);
    return;
  }
  const int64_t row = model.row(s, a);
  for (int32_t k = model.offsets[row]; k < model.offsets[row + 1]; ++k) {
    f(model.next_states[k], model.probabilities[k]);
  }
}

// P_pi(s) - P_a(s) as (next state, difference) pairs, each next state once,
// round-off differences (kProbabilityRoundOff) left out.
void OutcomeDifference(const Mdp& mdp, const internal::CsrView& model, int s,
                       int expert_action, int a,
                       std::vector<std::pair<int, double>>& difference) {
  difference.clear();
  ForEachOutcome(mdp, model, s, expert_action,
                 [&](int next, double p) { difference.emplace_back(next, p); });
  ForEachOutcome(mdp, model, s, a, [&](int next, double p) {
    difference.emplace_back(next, -p);
  });
  std::sort(difference.begin(), difference.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  size_t kept = 0;
  for (size_t i = 0; i < difference.size();) {
    const int next = difference[i].first;
    double sum = 0.0;
    for (; i < difference.size() && difference[i].first == next; ++i) {
      sum += difference[i].second;
    }
    if (std::abs(sum) > kProbabilityRoundOff) difference[kept++] = {next, sum};
  }
  difference.resize(kept);
}

// True when s has an available action other than the expert's: only then is
// there an inner min, hence an m(s) and rows D_a(s) R - m(s) >= 0.
bool HasAlternative(const Mdp& mdp, int s) {
  if (mdp.is_terminal(s)) return false;
  int available = 0;
  for (int a = 0; a < mdp.num_actions(); ++a)
    available += mdp.is_available(s, a);
  return available >= 2;
}

// m(s) for every s with an alternative action, the column of the inner min;
// -1 elsewhere.
// Its upper bound is valid: |V| <= bound / (1 - gamma) and P_pi(s) - P_a(s)
// has l1 norm <= 2. Bounding every column gives the dual simplex a dual
// feasible start; on LP planning that made CLP 4 to 6 times faster.
std::vector<int> AddMinTermColumns(const Mdp& mdp, double bound, double gamma,
                                   LpProblem& lp) {
  std::vector<int> min_term(mdp.num_states(), -1);
  // With one action there is no alternative to separate from, hence no m.
  if (mdp.num_actions() == 1) return min_term;
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (HasAlternative(mdp, s)) {
      min_term[s] = lp.AddColumn(0.0, 2.0 * bound / (1.0 - gamma), 1.0);
    }
  }
  return min_term;
}

// The dense rows D_a(s) = (P_pi(s) - P_a(s)) (I - gamma P_pi)^-1, as solutions
// x of (I - gamma P_pi)^T x = (P_pi(s) - P_a(s))^T, in batches.
void AddDenseRows(const Mdp& mdp, const DeterministicPolicy& expert,
                  double gamma, int reward, const std::vector<int>& min_term,
                  LpProblem& lp) {
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  // Transpose of I - gamma P_pi: entry (s', s) holds -gamma P_pi(s'|s).
  std::vector<Eigen::Triplet<double, int>> triplets;
  for (int s = 0; s < S; ++s) {
    triplets.emplace_back(s, s, 1.0);
    ForEachOutcome(mdp, model, s, expert[s], [&](int next, double p) {
      triplets.emplace_back(next, s, -gamma * p);
    });
  }
  SparseMatrix transpose(S, S);
  transpose.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SparseLU<SparseMatrix, Eigen::COLAMDOrdering<int>> lu;
  lu.compute(transpose);
  if (lu.info() != Eigen::Success) {
    throw InvalidInput("IRL: I - gamma P_pi is singular (" +
                       lu.lastErrorMessage() + ")");
  }

  struct Pending {
    int s;
    int a;
  };
  std::vector<Pending> pending;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(S, kBatch);
  std::vector<LpTerm> terms;
  std::vector<std::pair<int, double>> difference;
  const auto flush = [&] {
    if (pending.empty()) return;
    const Eigen::MatrixXd solved =
        lu.solve(rhs.leftCols(static_cast<Eigen::Index>(pending.size())));
    for (size_t j = 0; j < pending.size(); ++j) {
      const auto x = solved.col(static_cast<Eigen::Index>(j));
      const double drop = kDenseDropTolerance * x.cwiseAbs().maxCoeff();
      terms.clear();
      for (int next = 0; next < S; ++next) {
        if (std::abs(x[next]) > drop) {
          terms.push_back({reward + next, x[next]});
        }
      }
      terms.push_back({min_term[pending[j].s], -1.0});
      lp.AddRow(0.0, LpProblem::kInfinity, terms);
    }
    pending.clear();
    rhs.setZero();
  };
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) continue;
    for (int a = 0; a < model.num_actions; ++a) {
      if (a == expert[s] || !mdp.is_available(s, a)) continue;
      const Eigen::Index j = static_cast<Eigen::Index>(pending.size());
      OutcomeDifference(mdp, model, s, expert[s], a, difference);
      for (const auto& [next, p] : difference) rhs(next, j) = p;
      pending.push_back({s, a});
      if (static_cast<int>(pending.size()) == kBatch) flush();
    }
  }
  flush();
}

// The advantage rows (P_pi(s) - P_a(s)) V - m(s) >= 0 on value columns V,
// defined by (I - gamma P_pi) V = R(s) = R+(s) - R-(s).
void AddSparseRows(const Mdp& mdp, const DeterministicPolicy& expert,
                   double gamma, int value, int reward_plus, int reward_minus,
                   const std::vector<int>& min_term, LpProblem& lp) {
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  std::vector<LpTerm> terms;
  std::vector<std::pair<int, double>> difference;
  for (int s = 0; s < S; ++s) {
    terms.assign(
        {{value + s, 1.0}, {reward_plus + s, -1.0}, {reward_minus + s, 1.0}});
    // A self-loop names V(s) again; LpProblem sums it into 1 - gamma p.
    ForEachOutcome(mdp, model, s, expert[s], [&](int next, double p) {
      terms.push_back({value + next, -gamma * p});
    });
    lp.AddRow(0.0, 0.0, terms);
  }
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) continue;
    for (int a = 0; a < model.num_actions; ++a) {
      if (a == expert[s] || !mdp.is_available(s, a)) continue;
      terms.assign(1, LpTerm{min_term[s], -1.0});
      OutcomeDifference(mdp, model, s, expert[s], a, difference);
      for (const auto& [next, p] : difference) {
        terms.push_back({value + next, p});
      }
      lp.AddRow(0.0, LpProblem::kInfinity, terms);
    }
  }
}

IrlFormulation Resolve(IrlFormulation formulation, const Mdp& mdp) {
  if (formulation != IrlFormulation::kAutomatic) return formulation;
  return mdp.num_states() <= kIrlDenseStateLimit ? IrlFormulation::kDense
                                                 : IrlFormulation::kSparse;
}

void CheckInput(const Mdp& mdp, const DeterministicPolicy& expert,
                const IrlOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  ValidatePolicy(mdp, expert);
}

// A copy of `mdp` whose reward of each outcome is reward(s, next).
template <typename Reward>
Mdp WithRewards(const Mdp& mdp, Reward reward) {
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  MdpBuilder builder(S, model.num_actions);
  builder.Reserve(mdp.num_entries());
  for (int a = 0; a < model.num_actions; ++a) {
    for (int s = 0; s < S; ++s) {
      const int64_t row = model.row(s, a);
      for (int32_t k = model.offsets[row]; k < model.offsets[row + 1]; ++k) {
        builder.AddTransition(s, a, model.next_states[k],
                              model.probabilities[k],
                              reward(s, model.next_states[k]));
      }
      if (!mdp.is_available(s, a)) builder.SetUnavailable(s, a);
    }
  }
  std::vector<std::string> state_names(S);
  for (int s = 0; s < S; ++s) {
    state_names[s] = mdp.state_name(s);
    if (mdp.is_terminal(s)) builder.SetTerminal(s);
  }
  std::vector<std::string> action_names(model.num_actions);
  for (int a = 0; a < model.num_actions; ++a) {
    action_names[a] = mdp.action_name(a);
  }
  builder.SetStateNames(std::move(state_names));
  builder.SetActionNames(std::move(action_names));
  builder.SetStartDistribution(std::vector<double>(
      mdp.start_distribution().begin(), mdp.start_distribution().end()));
  if (mdp.grid()) builder.SetGrid(*mdp.grid());
  return std::move(builder).Build();
}

void CheckReward(const Mdp& mdp, std::span<const double> reward) {
  if (static_cast<int>(reward.size()) != mdp.num_states()) {
    throw InvalidInput(
        internal::StrFormat("reward has %zu values for %d states",
                            reward.size(), mdp.num_states()));
  }
}

// Q(s, pi(s)) - max_{a != pi(s)} Q(s, a) under `reward` in the LP's model, the
// least over non-terminal states, from an exact evaluation of pi.
double MinAdvantage(const Mdp& mdp, const DeterministicPolicy& expert,
                    std::span<const double> reward, double gamma) {
  const Mdp model = LpRewardModel(mdp, reward, gamma);
  const std::vector<double> v =
      EvaluatePolicyExact(model, expert, gamma).values;
  double least = std::numeric_limits<double>::infinity();
  for (int s = 0; s < model.num_states(); ++s) {
    if (model.is_terminal(s)) continue;
    const std::vector<double> q = ActionValues(model, v, gamma, s);
    for (int a = 0; a < model.num_actions(); ++a) {
      if (a != expert[s] && model.is_available(s, a)) {
        least = std::min(least, q[expert[s]] - q[a]);
      }
    }
  }
  return least;
}

// The bound on the optimum that weak duality gives from the backend's row
// duals y (c = A'y + d, LpResult's convention): for a maximisation,
// c'x <= sum_i sup_{r in [lower_i, upper_i]} y_i r + sum_j sup_{x_j in
// [lower_j, upper_j]} d_j x_j for every feasible x, with d = c - A'y recomputed
// here. Every IRL column is bounded, so the bound is finite once each y_i is
// clamped to the sign whose row bound is finite. It certifies the backend's
// answer: a wrong "optimum" (CLP's "scaled problem optimal, unscaled problem
// has dual infeasibilities" was 35 below the optimum on one LP) leaves a gap.
double DualBound(const LpProblem& lp, std::span<const double> dual) {
  const bool maximise = lp.sense() == LpSense::kMaximize;
  // Which bound the supremum (maximise) or infimum (minimise) of v z over
  // z in [lower, upper] takes.
  const auto extreme = [maximise](double v, double lower, double upper) {
    return (v > 0.0) == maximise ? v * upper : v * lower;
  };
  std::vector<double> y(dual.begin(), dual.end());
  double bound = lp.objective_offset();
  for (int i = 0; i < lp.num_rows(); ++i) {
    const double needed =
        (y[i] > 0.0) == maximise ? lp.row_upper()[i] : lp.row_lower()[i];
    if (y[i] == 0.0 || std::isinf(needed)) {
      y[i] = 0.0;
      continue;
    }
    bound += extreme(y[i], lp.row_lower()[i], lp.row_upper()[i]);
  }
  std::vector<double> d = lp.cost();
  for (int k = 0; k < lp.num_entries(); ++k) {
    d[lp.entry_col()[k]] -= lp.entry_value()[k] * y[lp.entry_row()[k]];
  }
  for (int j = 0; j < lp.num_cols(); ++j) {
    if (d[j] != 0.0)
      bound += extreme(d[j], lp.col_lower()[j], lp.col_upper()[j]);
  }
  return bound;
}

// Gaps between the primal objective and DualBound measured on correct answers
// are 1e-15 to 5e-11 relative; wrong "optima" miss by percents.
constexpr double kAcceptedGap = 1e-6;
// Primal violations accepted, in units of the tolerance the backend was given
// (relative to the solution's size): backends stay within 10 of them.
constexpr double kAcceptedViolation = 1e3;

// Empty if `result` is optimal for `lp` as far as we can check (primal
// feasible, and within kAcceptedGap of the dual bound); else why not, in a
// sentence that quotes the backend.
std::string CheckOptimum(const std::string& backend, const LpProblem& lp,
                         const LpResult& result, const LpOptions& options) {
  if (!result.optimal()) {
    return backend + ": " + LpStatusName(result.status) + ": " + result.message;
  }
  double largest = 0.0;
  for (const double x : result.primal) largest = std::max(largest, std::abs(x));
  const double violation = lp.MaxBoundViolation(result.primal);
  const double accepted_violation = kAcceptedViolation *
                                    options.primal_feasibility_tolerance *
                                    (1.0 + largest);
  if (!(violation <= accepted_violation)) {
    return internal::StrFormat(
        "%s reported an optimum that violates the LP by %s (accepted: %s): %s",
        backend.c_str(), internal::FormatNumber(violation).c_str(),
        internal::FormatNumber(accepted_violation).c_str(),
        result.message.c_str());
  }
  const double gap = std::abs(DualBound(lp, result.dual) - result.objective);
  const double accepted_gap = kAcceptedGap * (1.0 + std::abs(result.objective));
  if (!(gap <= accepted_gap)) {
    return internal::StrFormat(
        "%s reported an optimum %s away from what its own duals bound "
        "(accepted: %s), so not optimal: %s",
        backend.c_str(), internal::FormatNumber(gap).c_str(),
        internal::FormatNumber(accepted_gap).c_str(), result.message.c_str());
  }
  return {};
}

}  // namespace

const char* IrlFormulationName(IrlFormulation formulation) {
  return kFormulationNames.Name(formulation);
}

std::vector<std::string> IrlFormulationNames() {
  return kFormulationNames.Names();
}

IrlFormulation ParseIrlFormulation(std::string_view name) {
  return kFormulationNames.Parse(name);
}

bool IrlOptions::IsValid(std::string* error) const {
  if (!(gamma >= 0.0 && gamma < 1.0)) {
    *error = "IRL needs gamma in [0, 1) (terminal states are absorbing), got " +
             internal::FormatNumber(gamma);
    return false;
  }
  if (!(rmax > 0.0) || !std::isfinite(rmax)) {
    *error =
        "rmax must be a positive number, got " + internal::FormatNumber(rmax);
    return false;
  }
  if (!std::isfinite(2.0 * rmax / (1.0 - gamma))) {
    *error = internal::StrFormat(
        "rmax %s with gamma %s: values under R, up to 2 rmax / (1 - gamma), "
        "would overflow a double",
        internal::FormatNumber(rmax).c_str(),
        internal::FormatNumber(gamma).c_str());
    return false;
  }
  if (!(l1 >= 0.0) || !std::isfinite(l1)) {
    *error = "the l1 weight must be a number >= 0, got " +
             internal::FormatNumber(l1);
    return false;
  }
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    *error = "the IRL tolerance must be a positive number, got " +
             internal::FormatNumber(tolerance);
    return false;
  }
  return true;
}

std::vector<double> IrlLp::Reward(std::span<const double> x) const {
  std::vector<double> reward(x.begin() + reward_plus,
                             x.begin() + reward_plus + num_states);
  if (reward_minus >= 0) {
    for (int s = 0; s < num_states; ++s) reward[s] -= x[reward_minus + s];
  }
  return reward;
}

IrlLp BuildIrlLp(const Mdp& mdp, const DeterministicPolicy& expert,
                 const IrlOptions& options, IrlFormulation formulation,
                 bool normalised) {
  CheckInput(mdp, expert, options);
  const int S = mdp.num_states();
  const double gamma = options.gamma;
  const double bound = normalised ? 1.0 : options.rmax;
  const double l1_cost = normalised ? 0.0 : -options.l1;
  constexpr double kInf = LpProblem::kInfinity;
  IrlLp irl{LpProblem(LpSense::kMaximize), S};
  LpProblem& lp = irl.problem;
  std::vector<LpTerm> l1_norm;
  // The model's own states (Mdp::num_shown_states; the sink where an episode
  // has ended) are no place of the world to reward: R = 0 there.
  const auto reward_bound = [&](int s) {
    return s < mdp.num_shown_states() ? bound : 0.0;
  };

  if (formulation == IrlFormulation::kDense) {
    int64_t non_terminal = 0;
    for (int s = 0; s < S; ++s) non_terminal += !mdp.is_terminal(s);
    const int64_t entries = non_terminal * (mdp.num_actions() - 1) * (S + 1);
    if (entries > INT_MAX) {
      throw InvalidInput(internal::StrFormat(
          "the dense IRL formulation of %d states would need %lld LP "
          "entries, more than an LP holds; use the sparse one",
          S, static_cast<long long>(entries)));
    }
    // R(s) with t(s) >= |R(s)|: splitting R instead would double the dense
    // rows.
    irl.reward_plus = lp.num_cols();
    for (int s = 0; s < S; ++s) {
      lp.AddColumn(-reward_bound(s), reward_bound(s), 0.0);
    }
    const std::vector<int> min_term = AddMinTermColumns(mdp, bound, gamma, lp);
    if (normalised || options.l1 > 0.0) {
      const int abs = lp.num_cols();
      for (int s = 0; s < S; ++s) lp.AddColumn(0.0, bound, l1_cost);
      for (int s = 0; s < S; ++s) {
        lp.AddRow(-kInf, 0.0, {{irl.reward_plus + s, 1.0}, {abs + s, -1.0}});
        lp.AddRow(0.0, kInf, {{irl.reward_plus + s, 1.0}, {abs + s, 1.0}});
        l1_norm.push_back({abs + s, 1.0});
      }
    }
    AddDenseRows(mdp, expert, gamma, irl.reward_plus, min_term, lp);
  } else {
    // R = R+ - R-, both in [0, bound]: ||R||_1 = sum R+ + R- at the optimum
    // (l1 > 0 charges for both being positive), with no rows for |R|; that
    // leaves the simplex a third fewer rows.
    const int value = lp.num_cols();
    const double value_bound = bound / (1.0 - gamma);
    for (int s = 0; s < S; ++s) lp.AddColumn(-value_bound, value_bound, 0.0);
    irl.reward_plus = lp.num_cols();
    for (int s = 0; s < S; ++s) lp.AddColumn(0.0, reward_bound(s), l1_cost);
    irl.reward_minus = lp.num_cols();
    for (int s = 0; s < S; ++s) lp.AddColumn(0.0, reward_bound(s), l1_cost);
    for (int s = 0; s < S; ++s) {
      l1_norm.push_back({irl.reward_plus + s, 1.0});
      l1_norm.push_back({irl.reward_minus + s, 1.0});
    }
    const std::vector<int> min_term = AddMinTermColumns(mdp, bound, gamma, lp);
    AddSparseRows(mdp, expert, gamma, value, irl.reward_plus, irl.reward_minus,
                  min_term, lp);
  }
  if (normalised) lp.AddRow(-kInf, 1.0, l1_norm);
  return irl;
}

double IrlCollapseBound(const Mdp& mdp, double gamma) {
  int non_terminal = 0;
  for (int s = 0; s < mdp.num_states(); ++s)
    non_terminal += !mdp.is_terminal(s);
  return 2.0 * non_terminal / (1.0 - gamma);
}

IrlResult SolveIrl(const Mdp& mdp, const DeterministicPolicy& expert,
                   const IrlOptions& options, const LpSolver& solver,
                   const LpOptions& lp_options) {
  CheckInput(mdp, expert, options);
  std::string error;
  if (!lp_options.IsValid(&error)) throw InvalidInput(error);
  const Stopwatch stopwatch;
  IrlResult result;
  result.formulation = Resolve(options.formulation, mdp);
  result.lp_backend = solver.name();
  result.summary.algorithm =
      std::string("irl-") + IrlFormulationName(result.formulation);
  // The LP solved: rmax 1 (R and the objective scale with rmax), and l1 no
  // larger than twice the collapse bound, or 1 where the bound is 0 (above it
  // R = 0 is the only optimum, whatever l1), so that its costs stay within a
  // few orders of each other.
  IrlOptions unit = options;
  unit.rmax = 1.0;
  unit.l1 = std::min(options.l1,
                     std::max(1.0, 2.0 * IrlCollapseBound(mdp, options.gamma)));
  const IrlLp irl = BuildIrlLp(mdp, expert, unit, result.formulation);
  const LpProblem& lp = irl.problem;
  result.build_seconds = stopwatch.Seconds();
  result.lp = solver.Solve(lp, lp_options);
  const std::string backend = "LP " + result.lp_backend;
  Summary& summary = result.summary;
  summary.iterations = result.lp.iterations;
  summary.message = CheckOptimum(backend, lp, result.lp, lp_options);
  summary.termination = Termination::kFailed;
  if (summary.message.empty()) {
    summary.termination = Termination::kConverged;
    const std::vector<double> unit_reward = irl.Reward(result.lp.primal);
    // Least advantage and round-off are judged on the unit problem, relative
    // to rmax.
    const double unit_advantage =
        MinAdvantage(mdp, expert, unit_reward, options.gamma);
    result.expert_optimal = unit_advantage >= -options.tolerance;
    result.min_advantage = options.rmax * unit_advantage;
    result.objective = options.rmax * result.lp.objective;
    result.reward.reserve(unit_reward.size());
    result.reward_l1_norm = 0.0;
    result.nonzeros = 0;
    for (const double r : unit_reward) {
      result.reward.push_back(options.rmax * r);
      result.reward_l1_norm += options.rmax * std::abs(r);
      result.nonzeros += !IsRoundOff(r, unit);
    }
    summary.message = backend + ": " + result.lp.BriefReport();
    if (options.rmax != 1.0) {
      summary.message += " (solved for rmax 1, scaled by " +
                         internal::FormatNumber(options.rmax) + ")";
    }
  }
  result.lp.primal.clear();
  result.lp.dual.clear();
  result.lp.reduced_costs.clear();
  summary.seconds = stopwatch.Seconds();
  return result;
}

IrlThreshold IrlL1Threshold(const Mdp& mdp, const DeterministicPolicy& expert,
                            const IrlOptions& options, const LpSolver& solver,
                            const LpOptions& lp_options) {
  const LpProblem lp =
      BuildIrlLp(mdp, expert, options, Resolve(options.formulation, mdp),
                 /*normalised=*/true)
          .problem;
  IrlThreshold threshold;
  threshold.lp = solver.Solve(lp, lp_options);
  const std::string backend = "LP " + solver.name();
  threshold.message = CheckOptimum(backend, lp, threshold.lp, lp_options);
  if (threshold.message.empty()) {
    threshold.l1 = threshold.lp.objective;
    threshold.message = backend + ": " + threshold.lp.BriefReport();
  }
  threshold.lp.primal.clear();
  threshold.lp.dual.clear();
  threshold.lp.reduced_costs.clear();
  return threshold;
}

Mdp RewardOnArrivalModel(const Mdp& mdp, std::span<const double> reward) {
  CheckReward(mdp, reward);
  return WithRewards(mdp, [&](int, int next) { return reward[next]; });
}

Mdp LpRewardModel(const Mdp& mdp, std::span<const double> reward,
                  double gamma) {
  CheckReward(mdp, reward);
  if (!(gamma >= 0.0 && gamma < 1.0)) {
    throw InvalidInput("the LP's reward model needs gamma in [0, 1), got " +
                       internal::FormatNumber(gamma));
  }
  const double tail = gamma / (1.0 - gamma);
  return WithRewards(mdp, [&](int s, int next) {
    return reward[s] + (mdp.is_terminal(next) ? tail * reward[next] : 0.0);
  });
}

Replanning Replan(const Mdp& model, const DeterministicPolicy& expert,
                  double gamma, double tolerance) {
  PlanningOptions options;
  options.algorithm = PlanningAlgorithm::kPolicyIteration;
  options.gamma = gamma;
  options.tie_tolerance = tolerance;
  Replanning replanning;
  replanning.plan = Plan(model, options);
  // Policy iteration's policy kept its action on a tie; agreement is judged
  // against the documented rule, ties to the lowest action, and the bounds
  // follow the policy returned.
  PlanningResult& plan = replanning.plan;
  if (plan.summary.answered()) {
    plan.policy = PolicyFromValueFunction(model, plan.values, gamma, tolerance);
    internal::SetCertifiedBounds(model, plan.values, plan.policy, gamma,
                                 plan.summary.bellman_residual, plan.summary);
  }
  replanning.agreement =
      ComparePolicies(model, expert, replanning.plan.policy,
                      replanning.plan.values, gamma, tolerance);
  return replanning;
}

IrlReplanning ReplanOnReward(const Mdp& mdp, const DeterministicPolicy& expert,
                             std::span<const double> reward,
                             const IrlOptions& options) {
  CheckInput(mdp, expert, options);
  CheckReward(mdp, reward);
  std::vector<double> unit_reward(reward.begin(), reward.end());
  for (double& r : unit_reward) r /= options.rmax;
  return {Replan(RewardOnArrivalModel(mdp, unit_reward), expert, options.gamma,
                 options.tolerance),
          Replan(LpRewardModel(mdp, unit_reward, options.gamma), expert,
                 options.gamma, options.tolerance)};
}

std::vector<double> WithoutRoundOff(std::span<const double> reward,
                                    const IrlOptions& options) {
  std::vector<double> shown(reward.begin(), reward.end());
  for (double& r : shown) {
    if (IsRoundOff(r, options)) r = 0.0;
  }
  return shown;
}

}  // namespace bellman
