#include "bellman/mdp/analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

// The set X of EveryPolicyTerminates, as flags, in O(entries): a state leaves X
// once every one of its actions has an outcome outside X, and a state's leaving
// can only spoil the actions that lead to it, found through the transposed
// transitions.
std::vector<uint8_t> StatesThatCanAvoidTermination(const Mdp& mdp) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  const auto offsets = mdp.row_offsets();
  const auto next = mdp.next_states();
  const int64_t num_rows = static_cast<int64_t>(S) * A;

  // Predecessor rows of each state: CSR of the transpose, by next state.
  std::vector<int32_t> incoming_offsets(S + 1, 0);
  for (int32_t target : next) ++incoming_offsets[target + 1];
  for (int s = 0; s < S; ++s) incoming_offsets[s + 1] += incoming_offsets[s];
  std::vector<int32_t> incoming_rows(next.size());
  {
    std::vector<int32_t> fill(incoming_offsets.begin(),
                              incoming_offsets.end() - 1);
    for (int64_t row = 0; row < num_rows; ++row) {
      for (int32_t k = offsets[row]; k < offsets[row + 1]; ++k) {
        incoming_rows[fill[next[k]]++] = static_cast<int32_t>(row);
      }
    }
  }

  std::vector<uint8_t> inside(S);
  std::vector<uint8_t> row_leaves(num_rows, 0);
  std::vector<int> actions_that_stay(S, A);
  std::vector<int> left;  // states that have left X, not yet propagated
  for (int s = 0; s < S; ++s) {
    inside[s] = !mdp.is_terminal(s);
    if (!inside[s]) left.push_back(s);
  }
  while (!left.empty()) {
    const int target = left.back();
    left.pop_back();
    for (int32_t k = incoming_offsets[target]; k < incoming_offsets[target + 1];
         ++k) {
      const int32_t row = incoming_rows[k];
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

void CheckDiscount(const Mdp& mdp, double gamma) {
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw InvalidInput("gamma must be in [0, 1], got " +
                       internal::FormatNumber(gamma));
  }
  CheckValueRange(mdp, gamma);
  if (gamma < 1.0) return;
  const std::vector<uint8_t> inside = StatesThatCanAvoidTermination(mdp);
  int count = 0;
  int first = -1;
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (!inside[s]) continue;
    if (first < 0) first = s;
    ++count;
  }
  if (count > 0) {
    throw InvalidInput(internal::StrFormat(
        "gamma = 1 needs every policy to reach a terminal state, but "
        "from %s "
        "(first: %s) some policy never does; use gamma < 1",
        internal::Counted(count, "state").c_str(),
        mdp.state_name(first).c_str()));
  }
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
  const std::span<const double> rewards = mdp.rewards();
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
