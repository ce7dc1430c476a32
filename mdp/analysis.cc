#include "bellman/mdp/analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <span>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

// The rows (a * S + s) with an outcome in each state: the transitions'
// transpose, by next state, in CSR form. A row appears once per outcome.
struct IncomingRows {
  explicit IncomingRows(const Mdp& mdp) : offsets(mdp.num_states() + 1, 0) {
    const int S = mdp.num_states();
    const auto row_offsets = mdp.row_offsets();
    const auto next = mdp.next_states();
    const int64_t num_rows = static_cast<int64_t>(S) * mdp.num_actions();
    for (int32_t target : next) ++offsets[target + 1];
    for (int s = 0; s < S; ++s) offsets[s + 1] += offsets[s];
    rows.resize(next.size());
    std::vector<int32_t> fill(offsets.begin(), offsets.end() - 1);
    for (int64_t row = 0; row < num_rows; ++row) {
      for (int32_t k = row_offsets[row]; k < row_offsets[row + 1]; ++k) {
        rows[fill[next[k]]++] = static_cast<int32_t>(row);
      }
    }
  }
  std::span<const int32_t> Into(int s) const {
    return std::span<const int32_t>(rows).subspan(offsets[s],
                                                  offsets[s + 1] - offsets[s]);
  }

  std::vector<int32_t> offsets;
  std::vector<int32_t> rows;
};

// The set X of EveryPolicyTerminates, as flags, in O(entries): a state leaves X
// once every one of its actions has an outcome outside X, and a state's leaving
// can only spoil the actions that lead to it, found through the transposed
// transitions.
std::vector<uint8_t> StatesThatCanAvoidTermination(const Mdp& mdp) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  const int64_t num_rows = static_cast<int64_t>(S) * A;
  const IncomingRows incoming(mdp);

  std::vector<uint8_t> inside(S);
  std::vector<uint8_t> row_leaves(num_rows, 0);
  std::vector<int> actions_that_stay(S, A);
  std::vector<int> left;  // states that have left X, not yet propagated
  for (int s = 0; s < S; ++s) {
    // An unavailable action's row is empty, yet it keeps nobody inside X.
    if (mdp.has_unavailable_actions()) {
      actions_that_stay[s] = static_cast<int>(mdp.available_actions(s).size());
    }
    inside[s] = !mdp.is_terminal(s);
    if (!inside[s]) left.push_back(s);
  }
  while (!left.empty()) {
    const int target = left.back();
    left.pop_back();
    for (const int32_t row : incoming.Into(target)) {
      if (row_leaves[row]) continue;
      row_leaves[row] = 1;
      const int s = static_cast<int>(row % S);
      if (inside[s] && --actions_that_stay[s] == 0) {
        inside[s] = 0;
        left.push_back(s);
      }
    }
  }
  return inside;
}

// Breadth-first from the terminal states backwards along the rows `usable`
// allows (every row when empty): the states reached, and in `policy`, when
// given, an action at each whose row leads one step nearer.
std::vector<uint8_t> StatesThatReachTermination(
    const Mdp& mdp, const std::vector<uint8_t>& usable,
    DeterministicPolicy* policy) {
  const int S = mdp.num_states();
  const IncomingRows incoming(mdp);
  std::vector<uint8_t> reached(S, 0);
  std::vector<int> queue;
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) {
      reached[s] = 1;
      queue.push_back(s);
    }
  }
  for (size_t head = 0; head < queue.size(); ++head) {
    for (const int32_t row : incoming.Into(queue[head])) {
      const int s = static_cast<int>(row % S);
      if (reached[s] || (!usable.empty() && !usable[row])) continue;
      reached[s] = 1;
      if (policy != nullptr) (*policy)[s] = static_cast<int>(row / S);
      queue.push_back(s);
    }
  }
  return reached;
}

// Throws the gamma = 1 message for the states `reached` leaves out, if any:
// "gamma = 1 needs <what> from every state, but from 3 states (first: s4)
// <none>".
void CheckEveryStateReached(const Mdp& mdp, const std::vector<uint8_t>& reached,
                            const char* what, const char* none) {
  const auto missing = std::count(reached.begin(), reached.end(), 0);
  if (missing == 0) return;
  const int first = static_cast<int>(
      std::find(reached.begin(), reached.end(), 0) - reached.begin());
  throw InvalidInput(internal::StrFormat(
      "gamma = 1 needs %s from every state, but from %s (first: %s) %s; use "
      "gamma < 1",
      what, internal::Counted(missing, "state").c_str(),
      mdp.state_name(first).c_str(), none));
}

// Labels the strongly connected components of the graph whose nodes are the
// states `inside` flags and whose edges are the outcomes of the `kept` rows
// that land inside (Tarjan's algorithm, with an explicit stack so that a
// long chain does not overflow the call stack). Other states get -1.
void LabelStronglyConnected(const Mdp& mdp, const std::vector<uint8_t>& kept,
                            const std::vector<uint8_t>& inside,
                            std::vector<int>& component) {
  const int S = mdp.num_states();
  const int64_t num_rows = static_cast<int64_t>(S) * mdp.num_actions();
  const auto offsets = mdp.row_offsets();
  const auto next = mdp.next_states();
  std::vector<int> index(S, -1), low(S, 0);
  std::vector<uint8_t> on_stack(S, 0);
  std::vector<int> stack;
  // A state being explored and the next outcome of its rows to follow.
  struct Frame {
    int s;
    int64_t row;
    int32_t k;
  };
  std::vector<Frame> frames;
  int visited = 0, components = 0;
  std::fill(component.begin(), component.end(), -1);
  const auto enter = [&](int s) {
    index[s] = low[s] = visited++;
    stack.push_back(s);
    on_stack[s] = 1;
    frames.push_back({s, s, offsets[s]});
  };
  for (int root = 0; root < S; ++root) {
    if (!inside[root] || index[root] >= 0) continue;
    enter(root);
    while (!frames.empty()) {
      Frame& frame = frames.back();
      int descend_to = -1;
      while (frame.row < num_rows && descend_to < 0) {
        if (!kept[frame.row] || frame.k == offsets[frame.row + 1]) {
          frame.row += S;
          if (frame.row < num_rows) frame.k = offsets[frame.row];
          continue;
        }
        const int t = next[frame.k++];
        if (!inside[t]) continue;
        if (index[t] < 0) {
          descend_to = t;
        } else if (on_stack[t]) {
          low[frame.s] = std::min(low[frame.s], index[t]);
        }
      }
      if (descend_to >= 0) {
        enter(descend_to);  // invalidates `frame`
        continue;
      }
      const int s = frame.s;
      frames.pop_back();
      if (low[s] == index[s]) {
        int member = -1;
        do {
          member = stack.back();
          stack.pop_back();
          on_stack[member] = 0;
          component[member] = components;
        } while (member != s);
        ++components;
      }
      if (!frames.empty()) {
        low[frames.back().s] = std::min(low[frames.back().s], low[s]);
      }
    }
  }
}

// The maximal end components: `rows` flags the actions that belong to one
// (row a * S + s), `component` numbers each state's (-1: in none). From the
// states some policy can keep from terminating, and their actions whose
// outcomes all stay among them, an action leaves once an outcome is in
// another strongly connected component, and a state once it has no action
// left, until nothing changes (de Alfaro's algorithm).
struct EndComponents {
  std::vector<uint8_t> rows;
  std::vector<int> component;
};

EndComponents FindEndComponents(const Mdp& mdp) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  const int64_t num_rows = static_cast<int64_t>(S) * A;
  const auto offsets = mdp.row_offsets();
  const auto next = mdp.next_states();
  std::vector<uint8_t> inside = StatesThatCanAvoidTermination(mdp);
  EndComponents found{std::vector<uint8_t>(num_rows, 0),
                      std::vector<int>(S, -1)};
  if (std::find(inside.begin(), inside.end(), 1) == inside.end()) return found;
  std::vector<uint8_t>& kept = found.rows;
  for (int64_t row = 0; row < num_rows; ++row) {
    // A row with no outcome is no action a policy can take for ever.
    if (!inside[row % S] || offsets[row] == offsets[row + 1]) continue;
    kept[row] = std::all_of(next.begin() + offsets[row],
                            next.begin() + offsets[row + 1],
                            [&](int32_t t) { return inside[t] != 0; });
  }
  for (bool changed = true; changed;) {
    changed = false;
    LabelStronglyConnected(mdp, kept, inside, found.component);
    for (int64_t row = 0; row < num_rows; ++row) {
      if (!kept[row]) continue;
      const int home = found.component[row % S];
      for (int32_t k = offsets[row]; k < offsets[row + 1]; ++k) {
        if (found.component[next[k]] != home) {
          kept[row] = 0;
          changed = true;
          break;
        }
      }
    }
    for (int s = 0; s < S; ++s) {
      if (!inside[s]) continue;
      bool any = false;
      for (int a = 0; a < A && !any; ++a) any = kept[mdp.row(s, a)] != 0;
      if (!any) {
        inside[s] = 0;
        changed = true;
      }
    }
  }
  return found;
}

}  // namespace

bool EveryPolicyTerminates(const Mdp& mdp) {
  for (uint8_t flag : StatesThatCanAvoidTermination(mdp)) {
    if (flag) return false;
  }
  return true;
}

std::vector<uint8_t> ReachableFromStart(const Mdp& mdp) {
  const int S = mdp.num_states();
  const auto offsets = mdp.row_offsets();
  const auto next = mdp.next_states();
  const auto start = mdp.start_distribution();
  std::vector<uint8_t> reached(S, 0);
  std::vector<int> frontier;
  for (int s = 0; s < S; ++s) {
    if (start[s] > 0.0) {
      reached[s] = 1;
      frontier.push_back(s);
    }
  }
  while (!frontier.empty()) {
    const int s = frontier.back();
    frontier.pop_back();
    for (int a = 0; a < mdp.num_actions(); ++a) {
      const int64_t row = static_cast<int64_t>(a) * S + s;
      // Entries with p = 0 are never stored, so each one is a possible move.
      for (int32_t k = offsets[row]; k < offsets[row + 1]; ++k) {
        if (!reached[next[k]]) {
          reached[next[k]] = 1;
          frontier.push_back(next[k]);
        }
      }
    }
  }
  return reached;
}

DeterministicPolicy ProperPolicy(const Mdp& mdp) {
  DeterministicPolicy policy(mdp.num_states(), 0);
  CheckEveryStateReached(mdp, StatesThatReachTermination(mdp, {}, &policy),
                         "a policy that reaches a terminal state",
                         "no policy does");
  return policy;
}

void CheckStochasticShortestPath(const Mdp& mdp) {
  ProperPolicy(mdp);
  const EndComponents found = FindEndComponents(mdp);
  for (int s = 0; s < mdp.num_states(); ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      const int64_t row = mdp.row(s, a);
      if (!found.rows[row] || mdp.expected_rewards()[row] < 0.0) continue;
      const auto size = std::count(found.component.begin(),
                                   found.component.end(), found.component[s]);
      throw InvalidInput(internal::StrFormat(
          "gamma = 1 needs every policy that never reaches a terminal state "
          "to lose without bound, but a policy can stay for ever among %s "
          "taking action %s in state %s, whose reward %s is not negative; use "
          "gamma < 1",
          internal::Counted(size, "state").c_str(), mdp.action_name(a).c_str(),
          mdp.state_name(s).c_str(),
          internal::FormatNumber(mdp.expected_rewards()[row]).c_str()));
    }
  }
}

namespace {

void CheckDiscountRange(double gamma) {
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw InvalidInput("gamma must be in [0, 1], got " +
                       internal::FormatNumber(gamma));
  }
}

}  // namespace

void CheckDiscount(const Mdp& mdp, double gamma) {
  CheckDiscountRange(gamma);
  CheckValueRange(mdp, gamma);
  if (gamma == 1.0) CheckStochasticShortestPath(mdp);
}

namespace {

std::vector<uint8_t> StatesThePolicyLeadsToTermination(
    const Mdp& mdp, const std::function<bool(int s, int a)>& takes) {
  const int S = mdp.num_states();
  std::vector<uint8_t> taken(static_cast<size_t>(S) * mdp.num_actions());
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      taken[mdp.row(s, a)] = takes(s, a);
    }
  }
  return StatesThatReachTermination(mdp, taken, nullptr);
}

}  // namespace

bool PolicyTerminates(const Mdp& mdp,
                      const std::function<bool(int s, int a)>& takes) {
  const std::vector<uint8_t> reached =
      StatesThePolicyLeadsToTermination(mdp, takes);
  return std::find(reached.begin(), reached.end(), 0) == reached.end();
}

void CheckPolicyDiscount(const Mdp& mdp, double gamma,
                         const std::function<bool(int s, int a)>& takes) {
  CheckDiscountRange(gamma);
  CheckValueRange(mdp, gamma);
  if (gamma < 1.0) return;
  CheckEveryStateReached(mdp, StatesThePolicyLeadsToTermination(mdp, takes),
                         "the policy to reach a terminal state",
                         "it never does");
}

namespace {

// `value` with as many digits as it takes to tell it from its neighbours
// where FormatNumber's 12 would round it (a gamma of 1 - 1e-16 is not 1).
std::string FormatExactly(double value) {
  const std::string short_form = internal::FormatNumber(value);
  return std::strtod(short_form.c_str(), nullptr) == value
             ? short_form
             : internal::StrFormat("%.17g", value);
}

}  // namespace

void CheckValueRange(const Mdp& mdp, double gamma, int horizon,
                     double headroom) {
  // r(s,a) is a mean of the r(s,a,s'), so the stored outcomes bound it.
  const EntryRewards rewards = mdp.rewards();
  const auto largest = std::max_element(
      rewards.begin(), rewards.end(),
      [](double x, double y) { return std::abs(x) < std::abs(y); });
  if (largest == rewards.end()) return;  // every state terminal
  const double reward = std::abs(*largest);
  if (gamma >= 1.0 && horizon == kEndlessHorizon) return;
  // sum_{t<H} gamma^t, the most steps' worth of rewards a value adds up.
  double steps = 0.0;
  if (gamma >= 1.0) {
    steps = horizon;
  } else if (horizon == kEndlessHorizon) {
    steps = 1.0 / (1.0 - gamma);
  } else {
    steps = -std::expm1(horizon * std::log(gamma)) / (1.0 - gamma);
  }
  const double limit = kLargestValue / headroom;
  // reward * steps > limit, without the overflow of the product.
  if (reward <= limit / steps) return;
  const auto entry = static_cast<int32_t>(largest - rewards.begin());
  const std::span<const int32_t> offsets = mdp.row_offsets();
  const auto row = std::upper_bound(offsets.begin(), offsets.end(), entry) -
                   offsets.begin() - 1;
  const int s = static_cast<int>(row % mdp.num_states());
  const int a = static_cast<int>(row / mdp.num_states());
  const bool endless = horizon == kEndlessHorizon;
  const std::string sum =
      endless
          ? std::string("|r| / (1 - gamma)")
          : internal::StrFormat("|r| sum_{t<H} gamma^t with H = %d", horizon);
  // reward * steps in decimal, which may be beyond a double itself.
  const double exponent = std::log10(reward) + std::log10(steps);
  const double whole = std::floor(exponent);
  throw InvalidInput(internal::StrFormat(
      "the reward %s (state %s, action %s, next state %s) at gamma %s allows "
      "values up to %s = %.3ge%+.0f, more than the %.3g that leaves room for "
      "sums of values in a double; scale the rewards down or %s",
      internal::FormatNumber(*largest).c_str(), mdp.state_name(s).c_str(),
      mdp.action_name(a).c_str(),
      mdp.state_name(mdp.next_states()[entry]).c_str(),
      FormatExactly(gamma).c_str(), sum.c_str(),
      std::pow(10.0, exponent - whole), whole, limit,
      endless ? "lower gamma" : "shorten the horizon"));
}

}  // namespace bellman
