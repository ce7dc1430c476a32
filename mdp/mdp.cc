#include "bellman/mdp/mdp.h"

#include <algorithm>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {

int Mdp::num_terminal_states() const {
  return static_cast<int>(std::count(terminal_.begin(), terminal_.end(), 1));
}

std::string Mdp::state_name(int s) const {
  if (!state_names_.empty()) return state_names_[s];
  if (grid_)
    return internal::StrFormat("(%d,%d)", s / grid_->cols, s % grid_->cols);
  return internal::StrFormat("s%d", s);
}

std::string Mdp::action_name(int a) const {
  if (!action_names_.empty()) return action_names_[a];
  return internal::StrFormat("a%d", a);
}

int Mdp::first_available_action(int s) const {
  int a = 0;
  while (!is_available(s, a)) ++a;
  return a;
}

std::vector<int> Mdp::available_actions(int s) const {
  std::vector<int> actions;
  for (int a = 0; a < num_actions_; ++a) {
    if (is_available(s, a)) actions.push_back(a);
  }
  return actions;
}

Outcome Mdp::Step(int s, int a, Rng& rng) const {
  if (is_terminal(s)) return Outcome{s, 0.0, true};
  const int64_t r = row(s, a);
  const int32_t begin = row_offsets_[r];
  const int32_t last = row_offsets_[r + 1] - 1;
  // Only a terminal state or an unavailable action has an empty row.
  if (last < begin) {
    throw InvalidInput(internal::StrFormat(
        "state %d, action %d: the action is not available in that state", s,
        a));
  }
  const double u = UniformDouble(rng);
  double cumulative = 0.0;
  int32_t k = begin;
  // Rows sum to 1 up to rounding; the last entry takes whatever rounding
  // leaves.
  for (; k < last; ++k) {
    cumulative += probabilities_[k];
    if (u < cumulative) break;
  }
  const int next = next_states_[k];
  return Outcome{next, rewards()[k], is_terminal(next)};
}

int Mdp::SampleStartState(Rng& rng) const {
  return SampleIndex(start_.data(), num_states_, rng);
}

DenseTransitions Mdp::ToDense() const {
  const int64_t S = num_states_;
  const int64_t A = num_actions_;
  constexpr int64_t kMaxDoubles = int64_t{1} << 28;  // 2 GiB
  if (S * A > kMaxDoubles / S) {
    throw InvalidInput(internal::StrFormat(
        "dense transitions of %lld states and %lld actions would "
        "need %.1f GiB; "
        "use the sparse model",
        static_cast<long long>(S), static_cast<long long>(A),
        static_cast<double>(S) * A * S * 8 / (1 << 30)));
  }
  std::vector<double> values(S * A * S, 0.0);
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      double* out = &values[(s * A + a) * S];
      if (is_terminal(s)) {
        out[s] = 1.0;
        continue;
      }
      const int64_t r = row(s, a);
      for (int32_t k = row_offsets_[r]; k < row_offsets_[r + 1]; ++k) {
        out[next_states_[k]] += probabilities_[k];
      }
    }
  }
  return DenseTransitions(num_states_, num_actions_, std::move(values));
}

}  // namespace bellman
