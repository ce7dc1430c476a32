#include "bellman/algorithms/planning/average_reward.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/algorithms/planning/iteration_settings.h"
#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

constexpr char kAlgorithmName[] = "relative-value-iteration";

// A directed graph in CSR form: the edges of vertex v are
// targets[offsets[v] .. offsets[v + 1]).
struct Graph {
  std::vector<int64_t> offsets;
  std::vector<int32_t> targets;
};

// Tarjan's strongly connected components, with an explicit stack so that a
// long chain of states does not overflow the call stack. Returns a component
// number per vertex.
std::vector<int> StronglyConnectedComponents(const Graph& graph) {
  const int n = static_cast<int>(graph.offsets.size()) - 1;
  std::vector<int> index(n, -1), low(n, 0), component(n, -1);
  std::vector<uint8_t> on_stack(n, 0);
  std::vector<int> stack;
  struct Frame {
    int vertex;
    int64_t next_edge;
  };
  std::vector<Frame> frames;
  int counter = 0, components = 0;
  auto visit = [&](int v) {
    index[v] = low[v] = counter++;
    stack.push_back(v);
    on_stack[v] = 1;
    frames.push_back({v, graph.offsets[v]});
  };
  for (int root = 0; root < n; ++root) {
    if (index[root] != -1) continue;
    visit(root);
    while (!frames.empty()) {
      const int v = frames.back().vertex;
      const int64_t edge = frames.back().next_edge;
      if (edge < graph.offsets[v + 1]) {
        ++frames.back().next_edge;
        const int w = graph.targets[edge];
        if (index[w] == -1) {
          visit(w);
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      if (low[v] == index[v]) {
        int w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[w] = 0;
          component[w] = components;
        } while (w != v);
        ++components;
      }
      frames.pop_back();
      if (!frames.empty()) {
        const int parent = frames.back().vertex;
        low[parent] = std::min(low[parent], low[v]);
      }
    }
  }
  return component;
}

// The edges of the allowed actions of the states still in the running; a
// terminal state loops on itself.
Graph AllowedGraph(const Mdp& mdp, const std::vector<uint8_t>& allowed) {
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  Graph graph;
  graph.offsets.reserve(S + 1);
  graph.offsets.push_back(0);
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) graph.targets.push_back(s);
    for (int a = 0; a < model.num_actions; ++a) {
      const int64_t row = model.row(s, a);
      if (!allowed[row]) continue;
      for (int32_t k = model.offsets[row]; k < model.offsets[row + 1]; ++k) {
        graph.targets.push_back(model.next_states[k]);
      }
    }
    graph.offsets.push_back(static_cast<int64_t>(graph.targets.size()));
  }
  return graph;
}

}  // namespace

void CheckWeaklyCommunicating(const Mdp& mdp) {
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  const int A = model.num_actions;
  // The maximal end components, by removing what cannot be in one until
  // nothing changes: an action with an outcome outside its state's strongly
  // connected component (of the graph of the actions still allowed), a state
  // left with no action, and at once every action that can reach a removed
  // state, so that a removal spreads within one round rather than one layer
  // of states per round.
  // rows_reaching[reaching_offsets[n] ..]: the rows (s, a) with an outcome n.
  std::vector<int64_t> reaching_offsets(S + 1, 0);
  const int64_t entries = model.offsets[static_cast<int64_t>(S) * A];
  for (int64_t k = 0; k < entries; ++k) {
    ++reaching_offsets[model.next_states[k] + 1];
  }
  for (int s = 0; s < S; ++s) reaching_offsets[s + 1] += reaching_offsets[s];
  std::vector<int64_t> rows_reaching(entries);
  {
    std::vector<int64_t> filled(reaching_offsets.begin(),
                                reaching_offsets.end() - 1);
    for (int64_t row = 0; row < static_cast<int64_t>(S) * A; ++row) {
      for (int32_t k = model.offsets[row]; k < model.offsets[row + 1]; ++k) {
        rows_reaching[filled[model.next_states[k]]++] = row;
      }
    }
  }
  std::vector<uint8_t> allowed(static_cast<size_t>(S) * A, 0);
  std::vector<int> allowed_count(S, 0);
  std::vector<uint8_t> alive(S, 1);
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) continue;
    // An unavailable action's row is empty: it leaves no component, so it
    // must not count as an action that stays in one.
    for (int a = 0; a < A; ++a) {
      if (!mdp.is_available(s, a)) continue;
      allowed[model.row(s, a)] = 1;
      ++allowed_count[s];
    }
  }
  std::vector<int> removed;
  // Disallows `row`; a state left without actions joins `removed`.
  auto disallow = [&](int64_t row) {
    allowed[row] = 0;
    const int s = static_cast<int>(row % S);
    if (--allowed_count[s] == 0) {
      alive[s] = 0;
      removed.push_back(s);
    }
  };
  std::vector<int> component;
  for (bool changed = true; changed;) {
    changed = false;
    component = StronglyConnectedComponents(AllowedGraph(mdp, allowed));
    for (int s = 0; s < S; ++s) {
      if (!alive[s]) continue;
      for (int a = 0; a < A && alive[s]; ++a) {
        const int64_t row = model.row(s, a);
        if (!allowed[row]) continue;
        for (int32_t k = model.offsets[row]; k < model.offsets[row + 1]; ++k) {
          const int next = model.next_states[k];
          if (!alive[next] || component[next] != component[s]) {
            disallow(row);
            changed = true;
            break;
          }
        }
      }
    }
    while (!removed.empty()) {
      const int gone = removed.back();
      removed.pop_back();
      for (int64_t k = reaching_offsets[gone]; k < reaching_offsets[gone + 1];
           ++k) {
        if (allowed[rows_reaching[k]]) disallow(rows_reaching[k]);
      }
    }
  }
  // Where every end component is a terminal state every policy terminates,
  // and the gain is 0 everywhere: one answer, however many such states.
  int first = -1;
  int other = -1;
  bool only_terminal = true;
  for (int s = 0; s < S; ++s) {
    if (!alive[s]) continue;
    only_terminal = only_terminal && mdp.is_terminal(s);
    if (first == -1) {
      first = s;
    } else if (other == -1 && component[s] != component[first]) {
      other = s;
    }
  }
  if (other == -1 || only_terminal) return;
  auto described = [&](int state) {
    return mdp.state_name(state) +
           (mdp.is_terminal(state) ? " (terminal, gain 0)" : "");
  };
  throw InvalidInput(
      "the average-reward criterion needs a weakly communicating model, "
      "and this one is not: a policy can stay forever among states "
      "that include " +
      described(first) + ", and another among states that include " +
      described(other) + ", and their gains need not be equal");
}

bool AverageRewardOptions::IsValid(std::string* error) const {
  if (!(tau > 0.0 && tau <= 1.0)) {
    *error = "the aperiodicity tau must be in (0, 1], got " +
             internal::FormatNumber(tau);
    return false;
  }
  // The criterion has no discount: a gamma of 1 passes the shared checks.
  if (!IterationSettingsAreValid(1.0, tolerance, max_iterations, error)) {
    return false;
  }
  if (!(tie_tolerance >= 0.0) || !std::isfinite(tie_tolerance)) {
    *error = "tie tolerance must be a number >= 0, got " +
             internal::FormatNumber(tie_tolerance);
    return false;
  }
  return true;
}

AverageRewardResult SolveAverageReward(const Mdp& mdp,
                                       const AverageRewardOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  const int S = mdp.num_states();
  if (options.reference_state < 0 || options.reference_state >= S) {
    throw InvalidInput(
        internal::StrFormat("the reference state %d is not a state (0 to %d)",
                            options.reference_state, S - 1));
  }
  CheckValueRange(mdp, 0.0);
  CheckWeaklyCommunicating(mdp);
  const Stopwatch stopwatch;
  const internal::CsrView model(mdp);
  const double tau = options.tau;
  std::vector<double> v(S, 0.0), w(S, 0.0);
  AverageRewardResult result;
  Summary& summary = result.summary;
  summary.algorithm = kAlgorithmName;
  summary.termination = Termination::kIterationLimit;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    // -lowest and highest, so that one NaN-keeping max serves both.
    double negated_lowest = -std::numeric_limits<double>::infinity();
    double highest = -std::numeric_limits<double>::infinity();
    for (int s = 0; s < S; ++s) {
      // A terminal state loops on itself paying 0: T_tau V(s) = V(s).
      w[s] = mdp.is_terminal(s)
                 ? v[s]
                 : (1.0 - tau) * v[s] + model.OptimalBackup(s, v.data(), tau);
      const double difference = w[s] - v[s];
      highest = internal::MaxKeepingNaN(highest, difference);
      negated_lowest = internal::MaxKeepingNaN(negated_lowest, -difference);
    }
    const double span = highest + negated_lowest;
    summary.iterations = iteration;
    summary.last_change = span;
    summary.change_history.push_back(span);
    if (options.on_iteration) options.on_iteration(iteration, span);
    if (!std::isfinite(span)) {
      summary.termination = Termination::kDiverged;
      break;
    }
    result.gain_lower = -negated_lowest;
    result.gain_upper = highest;
    if (span < options.tolerance) {
      summary.termination = Termination::kConverged;
      break;
    }
    // The last sweep keeps V, to which the interval and the policy belong.
    if (iteration == options.max_iterations) break;
    const double shift = w[options.reference_state];
    for (int s = 0; s < S; ++s) v[s] = w[s] - shift;
  }
  summary.seconds = stopwatch.Seconds();
  const std::string sweeps = internal::Counted(summary.iterations, "sweep");
  if (summary.termination == Termination::kDiverged) {
    result.gain_lower = result.gain_upper =
        std::numeric_limits<double>::quiet_NaN();
    summary.message =
        DivergedMessage("relative values", sweeps, kRewardsOverflow);
    return result;
  }
  result.average_reward = 0.5 * (result.gain_lower + result.gain_upper);
  // argmax_a r + tau P V is the greedy action of the model itself too.
  result.policy =
      PolicyFromValueFunction(mdp, v, options.tau, options.tie_tolerance);
  const double reference = v[options.reference_state];
  result.bias.resize(S);
  for (int s = 0; s < S; ++s) result.bias[s] = tau * (v[s] - reference);
  summary.message =
      (summary.converged() ? "converged in "
                           : "NOT CONVERGED: stopped at the limit of ") +
      sweeps +
      internal::StrFormat(" (gain in [%.6g, %.6g], span %.3g)",
                          result.gain_lower, result.gain_upper,
                          summary.last_change);
  if (!summary.converged() && tau == 1.0) {
    summary.message += "; a periodic model never converges at tau 1: lower it";
  }
  return result;
}

PlanningResult PlanRelativeValueIteration(const Mdp& mdp,
                                          const PlanningOptions& options) {
  AverageRewardOptions average;
  average.tau = options.aperiodicity;
  average.tolerance = options.tolerance;
  average.max_iterations = options.max_iterations;
  average.tie_tolerance = options.tie_tolerance;
  average.on_iteration = options.on_iteration;
  AverageRewardResult solved = SolveAverageReward(mdp, average);
  PlanningResult result;
  result.values = std::move(solved.bias);
  result.policy = std::move(solved.policy);
  result.summary = std::move(solved.summary);
  result.gain_lower = solved.gain_lower;
  result.gain_upper = solved.gain_upper;
  return result;
}

}  // namespace bellman
