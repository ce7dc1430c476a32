#ifndef BELLMAN_MDP_MDP_H_
#define BELLMAN_MDP_MDP_H_

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bellman/mdp/base/random.h"
#include "bellman/mdp/grid_layout.h"

namespace bellman {

// What one sampled step returns.
struct Outcome {
  int next_state = -1;
  double reward = 0.0;
  bool done = false;  // next_state is terminal
};

// The course skeleton's generateTransitionMatrices: T[s][a][s'] as one dense
// array. A terminal state shows as a self-loop with probability 1, as the
// skeleton does; the sparse model stores it as an empty row (see Mdp). An
// unavailable action's row is all zeros.
class DenseTransitions {
 public:
  DenseTransitions(int num_states, int num_actions, std::vector<double> values)
      : num_states_(num_states),
        num_actions_(num_actions),
        values_(std::move(values)) {}

  double operator()(int s, int a, int next_state) const {
    return values_[(static_cast<int64_t>(s) * num_actions_ + a) * num_states_ +
                   next_state];
  }
  int num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }

 private:
  int num_states_;
  int num_actions_;
  std::vector<double> values_;  // index (s * A + a) * S + s'
};

// r(s,a,s') of each entry of an Mdp, in entry order, read-only (see
// Mdp::rewards()). Where every entry into a next state pays the same reward,
// as on the lakes (a hole's or the goal's reward is paid on entering it), the
// rewards are stored once per next state (S doubles) and looked up through
// the entry's next state; otherwise once per entry. Both read alike.
class EntryRewards {
 public:
  class Iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = double;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = double;

    Iterator() = default;
    double operator*() const { return (*rewards_)[k_]; }
    Iterator& operator++() {
      ++k_;
      return *this;
    }
    Iterator operator++(int) {
      Iterator before = *this;
      ++k_;
      return before;
    }
    difference_type operator-(const Iterator& other) const {
      return k_ - other.k_;
    }
    bool operator==(const Iterator& other) const { return k_ == other.k_; }

   private:
    friend class EntryRewards;
    Iterator(const EntryRewards* rewards, int64_t k)
        : rewards_(rewards), k_(k) {}
    const EntryRewards* rewards_ = nullptr;
    int64_t k_ = 0;
  };

  double operator[](int64_t k) const {
    return per_entry_ != nullptr ? per_entry_[k]
                                 : by_next_state_[next_states_[k]];
  }
  int64_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  Iterator begin() const { return Iterator(this, 0); }
  Iterator end() const { return Iterator(this, size_); }
  // The per-next-state form's array (r by s'), or empty where the rewards
  // are stored per entry.
  std::span<const double> by_next_state() const {
    return per_entry_ != nullptr
               ? std::span<const double>()
               : std::span<const double>(by_next_state_, by_next_state_size_);
  }

 private:
  friend class Mdp;
  EntryRewards(const double* per_entry, const int32_t* next_states,
               std::span<const double> by_next_state, int64_t size)
      : per_entry_(per_entry),
        next_states_(next_states),
        by_next_state_(by_next_state.data()),
        by_next_state_size_(by_next_state.size()),
        size_(size) {}
  const double* per_entry_;  // null in the per-next-state form
  const int32_t* next_states_;
  const double* by_next_state_;
  size_t by_next_state_size_;
  int64_t size_;
};

// A finite MDP: S states, A actions, transition probabilities P(s'|s,a), a
// reward r(s,a,s') paid on each transition, terminal (absorbing) states, and a
// start distribution rho. Built once by MdpBuilder, then read-only and cheap to
// share by const reference. Algorithms read the arrays below directly.
//
// Storage. The transitions are one row-major CSR matrix of A*S rows and S
// columns, action-major: row a*S + s holds P(.|s,a). Its entries are sorted by
// next state, duplicates merged, zero probabilities dropped; a parallel array
// gives the reward r(s,a,s') of each entry (EntryRewards: stored per next
// state where the rewards allow, else per entry). For S = 2, A = 2, state 1
// terminal, action 0 from state 0 staying with probability 0.25 (reward 0) and
// moving to 1 with 0.75 (reward 1), action 1 moving to 1 surely (reward -1):
//
// clang-format off
//                          P(s'|s,a)          r(s,a,s')
//   row  (s,a)        s'=0  s'=1        s'=0  s'=1
//    0   (0,0)     [  0.25  0.75 ]   [     0     1 ]
//    1   (1,0)     [             ]   [             ]   terminal: empty
//    2   (0,1)     [           1 ]   [          -1 ]
//    3   (1,1)     [             ]   [             ]   terminal: empty
//
//                      --row 0--  row 2
//   next_states      = [ 0,    1,    1 ]
//   probabilities    = [ 0.25, 0.75, 1 ]
//   rewards          = [ 0,    1,   -1 ]
//   row_offsets      = [ 0, 2, 2, 3, 3 ]   row r holds entries offsets[r] to
//                                            offsets[r + 1] - 1
//   expected_rewards = [ 0.75, 0, -1, 0 ]  r(s,a) = sum of P r, one per row
// clang-format on
//
// A terminal state's rows are empty, so every backup gives it value 0 with no
// special case, and its "absorbing self-loop" exists only in the dense and
// sampled views. Offsets and indices are int32: the builder refuses models of
// 2^31 entries or more.
//
// Action sets. Every action is available in every state unless the builder
// was told otherwise (MdpBuilder::SetUnavailable). An unavailable pair (s, a)
// has an empty row, like a terminal state, and r(s,a) = 0 in
// expected_rewards(); what sets it apart is the availability mask, one flag
// per row, stored only when some pair is unavailable, so that a model whose
// actions are all available costs nothing more. Every non-terminal state has
// at least one available action; a terminal state takes no action, so every
// action counts as available there (a policy may name any). The contract for
// the algorithms: an unavailable action is never chosen, drawn or compared
// against; its Q-value is undefined (reported as NaN, null in JSON); a policy
// that takes one is refused (ValidatePolicy). In the backups this is the law
// "unavailable = reward -infinity": backup_rewards() holds r(s,a) or
// -infinity, so every maximum over actions skips an unavailable one with no
// branch, and the planners read that array.
class Mdp {
 public:
  int num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }
  int64_t num_entries() const {
    return static_cast<int64_t>(next_states_.size());
  }

  // Row of (s, a) in the CSR arrays.
  int64_t row(int s, int a) const {
    return static_cast<int64_t>(a) * num_states_ + s;
  }
  std::span<const int32_t> row_offsets() const { return row_offsets_; }
  std::span<const int32_t> next_states() const { return next_states_; }
  std::span<const double> probabilities() const { return probabilities_; }
  // r(s,a,s') of entry k is rewards()[k]. Planners need only r(s,a), below.
  EntryRewards rewards() const {
    return EntryRewards(
        rewards_by_next_state_.empty() ? rewards_.data() : nullptr,
        next_states_.data(), rewards_by_next_state_, num_entries());
  }
  // r(s,a) = sum over s' of P(s'|s,a) r(s,a,s'), one per row (index a*S + s).
  std::span<const double> expected_rewards() const { return expected_rewards_; }
  double expected_reward(int s, int a) const {
    return expected_rewards_[row(s, a)];
  }

  // True when some non-terminal state lacks some action.
  bool has_unavailable_actions() const { return !available_.empty(); }
  bool is_available(int s, int a) const {
    return available_.empty() || available_[row(s, a)] != 0;
  }
  // One flag per row (index a*S + s, 1 = available); empty when every action
  // is available everywhere.
  std::span<const uint8_t> availability() const { return available_; }
  // The lowest-index available action of s (0 when all are available).
  int first_available_action(int s) const;
  // The available actions of s, in increasing order.
  std::vector<int> available_actions(int s) const;
  // r(s,a) for an available pair, -infinity for an unavailable one, one per
  // row: the reward the backups add, so that max_a Q(s,a) ranges over the
  // available actions alone. The same array as expected_rewards() when every
  // action is available.
  std::span<const double> backup_rewards() const {
    return available_.empty() ? std::span<const double>(expected_rewards_)
                              : std::span<const double>(backup_rewards_);
  }

  // The world's own states are 0 .. num_shown_states() - 1 (all of them
  // unless the builder was told otherwise). Any states after them belong to
  // the model alone: the import of a Gymnasium table adds one, where its
  // terminated transitions end (worlds/mdp_json.h). Such a state is terminal,
  // has no start mass, no grid cell, and no name of the world's. To the
  // algorithms it is an ordinary terminal state; the tools show only the
  // world's states (values, policies, tables, pictures, counts) and read
  // per-state inputs (policy and feature files) with one entry per shown
  // state.
  int num_shown_states() const { return num_shown_states_; }

  bool is_terminal(int s) const { return terminal_[s] != 0; }
  std::span<const uint8_t> terminal_flags() const { return terminal_; }
  int num_terminal_states() const;

  // rho over states; sums to 1.
  std::span<const double> start_distribution() const { return start_; }

  // Names given at build time; otherwise "(row,col)" on a grid, else
  // "s<index>".
  std::string state_name(int s) const;
  // Names given at build time, else "a<index>".
  std::string action_name(int a) const;
  const std::optional<GridLayout>& grid() const { return grid_; }

  // Samples s' ~ P(.|s,a) and returns it with the reward of that transition.
  // From a terminal state it stays put with reward 0 and done = true. Throws
  // InvalidInput for an action not available in s.
  Outcome Step(int s, int a, Rng& rng) const;
  // Samples s_1 ~ rho.
  int SampleStartState(Rng& rng) const;

  // Dense T[s][a][s']. Throws InvalidInput when S*A*S doubles would exceed 2
  // GiB.
  DenseTransitions ToDense() const;

 private:
  friend class MdpBuilder;
  Mdp() = default;

  int num_states_ = 0;
  int num_shown_states_ = 0;
  int num_actions_ = 0;
  std::vector<int32_t> row_offsets_;
  std::vector<int32_t> next_states_;
  std::vector<double> probabilities_;
  // One of the two holds the rewards: r(s,a,s') per entry, or by s' (then
  // rewards_ is empty; see EntryRewards).
  std::vector<double> rewards_;
  std::vector<double> rewards_by_next_state_;
  std::vector<double> expected_rewards_;
  // Empty unless some pair is unavailable; then one entry per row each.
  std::vector<uint8_t> available_;
  std::vector<double> backup_rewards_;
  std::vector<uint8_t> terminal_;
  std::vector<double> start_;
  std::vector<std::string> state_names_;
  std::vector<std::string> action_names_;
  std::optional<GridLayout> grid_;
};

}  // namespace bellman

#endif  // BELLMAN_MDP_MDP_H_
