#include "bellman/mdp/mdp_builder.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/huge_pages.h"

namespace bellman {

MdpBuilder::MdpBuilder(int num_states, int num_actions)
    : num_states_(num_states),
      num_shown_states_(num_states),
      num_actions_(num_actions) {
  if (num_states <= 0 || num_actions <= 0) {
    Fail(internal::StrFormat(
        "an MDP needs at least one state and one action (got %d states, "
        "%d actions)",
        num_states, num_actions));
  }
  if (static_cast<int64_t>(num_states) * num_actions >
      std::numeric_limits<int32_t>::max() - 1) {
    Fail(internal::StrFormat(
        "%d states x %d actions is more rows than the model can index "
        "(2^31 - 1)",
        num_states, num_actions));
  }
  terminal_.assign(num_states, 0);
  internal::AssignOnHugePages(reward_by_next_state_,
                              static_cast<size_t>(num_states),
                              std::numeric_limits<double>::quiet_NaN());
  internal::AssignOnHugePages(
      row_offsets_, static_cast<size_t>(num_states) * num_actions + 1, 0);
}

void MdpBuilder::Fail(const std::string& message) const {
  throw InvalidInput(context_.empty() ? message : context_ + ": " + message);
}

void MdpBuilder::FailSum(const std::string& message) const {
  throw ProbabilitySumError(context_.empty() ? message
                                             : context_ + ": " + message);
}

void MdpBuilder::Reserve(int64_t num_outcomes) {
  internal::ReserveOnHugePages(next_states_, num_outcomes);
  internal::ReserveOnHugePages(probabilities_, num_outcomes);
  if (rewards_per_outcome_)
    internal::ReserveOnHugePages(rewards_, num_outcomes);
  reserved_outcomes_ = num_outcomes;
}

void MdpBuilder::CheckPair(int s, int a) const {
  if (s < 0 || s >= num_states_) {
    Fail(internal::StrFormat("state %d out of range [0, %d)", s, num_states_));
  }
  if (a < 0 || a >= num_actions_) {
    Fail(internal::StrFormat("state %d: action %d out of range [0, %d)", s, a,
                             num_actions_));
  }
}

void MdpBuilder::AddTransition(int s, int a, int next_state, double probability,
                               double reward) {
  CheckPair(s, a);
  if (next_state < 0 || next_state >= num_states_) {
    Fail(internal::StrFormat(
        "state %d, action %d: next state %d out of range [0, %d)", s, a,
        next_state, num_states_));
  }
  if (!std::isfinite(probability) || probability < 0.0) {
    Fail(internal::StrFormat(
        "state %d, action %d, next state %d: probability %s is not a "
        "number in [0, 1]",
        s, a, next_state, internal::FormatNumber(probability).c_str()));
  }
  if (!std::isfinite(reward)) {
    Fail(internal::StrFormat(
        "state %d, action %d, next state %d: reward %s is not finite", s, a,
        next_state, internal::FormatNumber(reward).c_str()));
  }
  if (next_states_.size() >=
      static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
    Fail("more than 2^31 - 1 outcomes: the model would be too large to index");
  }
  if (!rewards_per_outcome_) {
    double& shared = reward_by_next_state_[next_state];
    if (std::isnan(shared)) {
      shared = reward;
    } else if (std::bit_cast<uint64_t>(shared) !=
               std::bit_cast<uint64_t>(reward)) {
      StoreRewardsPerOutcome();
    }
  }
  const int32_t row = a * num_states_ + s;
  if (in_row_order_ && row < last_row_) RecordRowsOfOutcomes();
  if (!in_row_order_) row_of_outcome_.push_back(row);
  last_row_ = row;
  ++row_offsets_[row + 1];
  next_states_.push_back(next_state);
  probabilities_.push_back(probability);
  if (rewards_per_outcome_) rewards_.push_back(reward);
}

// Gives each outcome so far its reward (the one of its next state), from
// which the rewards are kept per outcome.
void MdpBuilder::StoreRewardsPerOutcome() {
  internal::ReserveOnHugePages(
      rewards_, std::max<size_t>(static_cast<size_t>(reserved_outcomes_),
                                 next_states_.size() + 1));
  for (const int32_t next : next_states_) {
    rewards_.push_back(reward_by_next_state_[next]);
  }
  reward_by_next_state_ = {};
  rewards_per_outcome_ = true;
}

void MdpBuilder::SetTerminal(int s) {
  if (s < 0 || s >= num_states_) {
    Fail(internal::StrFormat("terminal state %d out of range [0, %d)", s,
                             num_states_));
  }
  terminal_[s] = 1;
}

void MdpBuilder::SetUnavailable(int s, int a) {
  CheckPair(s, a);
  if (available_.empty()) {
    available_.assign(static_cast<size_t>(num_states_) * num_actions_, 1);
  }
  available_[static_cast<int64_t>(a) * num_states_ + s] = 0;
}

// Makes every action of a terminal state available, refuses a non-terminal
// state with none, and drops the mask when nothing is left unavailable.
void MdpBuilder::CheckActionSets() {
  if (available_.empty()) return;
  const int S = num_states_;
  bool all_available = true;
  for (int s = 0; s < S; ++s) {
    int available = 0;
    for (int a = 0; a < num_actions_; ++a) {
      uint8_t& flag = available_[static_cast<int64_t>(a) * S + s];
      if (terminal_[s]) flag = 1;
      available += flag;
    }
    if (available == 0) {
      Fail(internal::StrFormat(
          "state %d has no available action (a state that takes no action "
          "must be terminal)",
          s));
    }
    all_available = all_available && available == num_actions_;
  }
  if (all_available) available_ = {};
}

void MdpBuilder::SetStartDistribution(std::vector<double> start) {
  start_ = std::move(start);
}

void MdpBuilder::SetStartState(int s) {
  if (s < 0 || s >= num_states_) {
    Fail(internal::StrFormat("start state %d out of range [0, %d)", s,
                             num_states_));
  }
  start_.assign(num_states_, 0.0);
  start_[s] = 1.0;
}

void MdpBuilder::SetNumShownStates(int count) {
  if (count < 1 || count > num_states_) {
    Fail(internal::StrFormat("%d shown states for a model of %d states", count,
                             num_states_));
  }
  num_shown_states_ = count;
}

void MdpBuilder::SetStateNames(std::vector<std::string> names) {
  state_names_ = std::move(names);
}
void MdpBuilder::SetActionNames(std::vector<std::string> names) {
  action_names_ = std::move(names);
}
void MdpBuilder::SetGrid(GridLayout grid) { grid_ = std::move(grid); }

void MdpBuilder::SetRowSumTolerance(double tolerance) {
  // Rows within the tolerance are rescaled to sum to 1: a looser one would
  // silently rewrite models that are plainly wrong.
  constexpr double kLargestTolerance = 1e-3;
  if (!(tolerance >= 0.0 && tolerance <= kLargestTolerance)) {
    Fail("row-sum tolerance must be in [0, 0.001], got " +
         internal::FormatNumber(tolerance));
  }
  row_sum_tolerance_ = tolerance;
}

void MdpBuilder::SetContext(std::string context) {
  context_ = std::move(context);
}

// Switches to keeping each outcome's row. Until now rows came in order, so the
// counts say which row each earlier outcome belongs to.
void MdpBuilder::RecordRowsOfOutcomes() {
  in_row_order_ = false;
  row_of_outcome_.reserve(next_states_.capacity());
  const int32_t num_rows = static_cast<int32_t>(row_offsets_.size()) - 1;
  for (int32_t row = 0; row < num_rows; ++row) {
    row_of_outcome_.insert(row_of_outcome_.end(), row_offsets_[row + 1], row);
  }
}

// A stable counting sort by row: outcomes of one row keep the order they came
// in.
void MdpBuilder::SortIntoRowOrder() {
  std::vector<int64_t> position(row_offsets_.size(), 0);
  std::partial_sum(row_offsets_.begin(), row_offsets_.end(), position.begin());
  const size_t n = row_of_outcome_.size();
  std::vector<int32_t> next(n);
  std::vector<double> probabilities(n), rewards(rewards_per_outcome_ ? n : 0);
  for (size_t i = 0; i < n; ++i) {
    const int64_t to = position[row_of_outcome_[i]]++;
    next[to] = next_states_[i];
    probabilities[to] = probabilities_[i];
    if (rewards_per_outcome_) rewards[to] = rewards_[i];
  }
  row_of_outcome_ = {};
  next_states_ = std::move(next);
  probabilities_ = std::move(probabilities);
  rewards_ = std::move(rewards);
  in_row_order_ = true;
}

// Within each row (outcomes already grouped by row): sort by next state, merge
// equal next states, drop zero probabilities, check and rescale the sum. Writes
// the result over the front of the same arrays, and the row counts become CSR
// offsets.
void MdpBuilder::CompactRows() {
  const int64_t num_rows = static_cast<int64_t>(row_offsets_.size()) - 1;
  size_t read = 0;
  size_t write = 0;
  // Scratch for one row, reused across rows so that building allocates per
  // model, not per row. The merged row is never longer than the input row and
  // starts at or before it, so it is staged here before it overwrites the
  // input.
  std::vector<size_t> order;
  std::vector<int32_t> next;
  std::vector<double> p, merged_rewards;
  for (int64_t row = 0; row < num_rows; ++row) {
    const int s = static_cast<int>(row % num_states_);
    const int a = static_cast<int>(row / num_states_);
    const size_t begin = read;
    const size_t end = read + row_offsets_[row + 1];
    read = end;

    if (terminal_[s]) {
      if (end > begin) {
        Fail(internal::StrFormat(
            "state %d is terminal but has outcomes for action %d; terminal "
            "states are absorbing and take none",
            s, a));
      }
      row_offsets_[row + 1] = static_cast<int32_t>(write);
      continue;
    }
    if (!available_.empty() && !available_[row]) {
      if (end > begin) {
        Fail(internal::StrFormat(
            "state %d, action %d: outcomes given for an action that is not "
            "available in that state",
            s, a));
      }
      row_offsets_[row + 1] = static_cast<int32_t>(write);
      continue;
    }
    if (end == begin) {
      // A file that names its states and actions is read by those names.
      const std::string state = static_cast<size_t>(s) < state_names_.size()
                                    ? state_names_[s]
                                    : std::to_string(s);
      const std::string action = static_cast<size_t>(a) < action_names_.size()
                                     ? action_names_[a]
                                     : std::to_string(a);
      Fail(internal::StrFormat(
          "state %s, action %s: no outcomes (every non-terminal state "
          "needs a distribution over next states for every action)",
          state.c_str(), action.c_str()));
    }
    order.resize(end - begin);
    std::iota(order.begin(), order.end(), begin);
    // Insertion sort: rows are short, and std::stable_sort would allocate per
    // row.
    for (size_t i = 1; i < order.size(); ++i) {
      const size_t moving = order[i];
      size_t j = i;
      for (; j > 0 && next_states_[order[j - 1]] > next_states_[moving]; --j) {
        order[j] = order[j - 1];
      }
      order[j] = moving;
    }
    double sum = 0.0;
    size_t k = 0;
    next.clear();
    p.clear();
    merged_rewards.clear();
    while (k < order.size()) {
      const int32_t target = next_states_[order[k]];
      const double first_reward = RewardOfOutcome(order[k]);
      double probability = 0.0;
      double weighted_reward = 0.0;
      bool same_reward = true;
      for (; k < order.size() && next_states_[order[k]] == target; ++k) {
        const double reward = RewardOfOutcome(order[k]);
        probability += probabilities_[order[k]];
        weighted_reward += probabilities_[order[k]] * reward;
        same_reward = same_reward && std::bit_cast<uint64_t>(reward) ==
                                         std::bit_cast<uint64_t>(first_reward);
      }
      sum += probability;
      if (probability == 0.0) continue;
      next.push_back(target);
      p.push_back(probability);
      // The mean of equal rewards is that reward, which the division would
      // round: the per-state and per-outcome forms keep it exactly alike.
      merged_rewards.push_back(same_reward ? first_reward
                                           : weighted_reward / probability);
    }
    CheckRowSum(s, a, sum);
    for (size_t i = 0; i < next.size(); ++i) {
      next_states_[write] = next[i];
      probabilities_[write] = p[i] / sum;
      if (rewards_per_outcome_) rewards_[write] = merged_rewards[i];
      ++write;
    }
    row_offsets_[row + 1] = static_cast<int32_t>(write);
  }
  // No shrink_to_fit: merging removes few outcomes, and shrinking would copy
  // the arrays, doubling the peak memory for a moment.
  next_states_.resize(write);
  probabilities_.resize(write);
  if (rewards_per_outcome_) rewards_.resize(write);
}

void MdpBuilder::CheckRowSum(int s, int a, double sum) const {
  if (!(std::abs(sum - 1.0) <= row_sum_tolerance_)) {
    FailSum(internal::StrFormat(
        "state %d, action %d: probabilities sum to %s, not 1 (tolerance %s)", s,
        a, internal::FormatNumber(sum).c_str(),
        internal::FormatNumber(row_sum_tolerance_).c_str()));
  }
}

Mdp MdpBuilder::Build() && {
  const int S = num_states_;
  if (start_.empty()) {
    start_.assign(S, 0.0);
    start_[0] = 1.0;
  }
  if (static_cast<int>(start_.size()) != S) {
    Fail(internal::StrFormat("start distribution has %zu entries for %d states",
                             start_.size(), S));
  }
  double start_sum = 0.0;
  for (int s = 0; s < S; ++s) {
    if (!std::isfinite(start_[s]) || start_[s] < 0.0) {
      Fail(internal::StrFormat(
          "start probability of state %d is %s, not a number in [0, 1]", s,
          internal::FormatNumber(start_[s]).c_str()));
    }
    start_sum += start_[s];
  }
  if (!(std::abs(start_sum - 1.0) <= row_sum_tolerance_)) {
    FailSum(internal::StrFormat(
        "start distribution sums to %s, not 1 (tolerance %s)",
        internal::FormatNumber(start_sum).c_str(),
        internal::FormatNumber(row_sum_tolerance_).c_str()));
  }
  for (double& p : start_) p /= start_sum;
  if (!state_names_.empty() && static_cast<int>(state_names_.size()) != S) {
    Fail(internal::StrFormat("%zu state names for %d states",
                             state_names_.size(), S));
  }
  if (!action_names_.empty() &&
      static_cast<int>(action_names_.size()) != num_actions_) {
    Fail(internal::StrFormat("%zu action names for %d actions",
                             action_names_.size(), num_actions_));
  }
  const int shown = num_shown_states_;
  std::string grid_error;
  if (grid_ && !grid_->IsValid(shown, num_actions_, &grid_error)) {
    Fail(grid_error);
  }
  for (int s = shown; s < S; ++s) {
    if (!terminal_[s] || start_[s] != 0.0) {
      Fail(internal::StrFormat(
          "state %d is not shown, so it must be terminal and have "
          "no start probability",
          s));
    }
  }

  CheckActionSets();
  if (!in_row_order_) SortIntoRowOrder();
  CompactRows();
  Mdp mdp;
  mdp.row_offsets_ = std::move(row_offsets_);

  mdp.num_states_ = S;
  mdp.num_shown_states_ = shown;
  mdp.num_actions_ = num_actions_;
  mdp.next_states_ = std::move(next_states_);
  mdp.probabilities_ = std::move(probabilities_);
  if (rewards_per_outcome_) {
    mdp.rewards_ = std::move(rewards_);
  } else {
    // States no outcome enters: their reward is never read.
    for (double& reward : reward_by_next_state_) {
      if (std::isnan(reward)) reward = 0.0;
    }
    mdp.rewards_by_next_state_ = std::move(reward_by_next_state_);
  }
  const EntryRewards rewards = mdp.rewards();
  const int64_t num_rows = static_cast<int64_t>(S) * num_actions_;
  internal::AssignOnHugePages(mdp.expected_rewards_, num_rows, 0.0);
  for (int64_t row = 0; row < num_rows; ++row) {
    double r = 0.0;
    for (int32_t k = mdp.row_offsets_[row]; k < mdp.row_offsets_[row + 1];
         ++k) {
      r += mdp.probabilities_[k] * rewards[k];
    }
    mdp.expected_rewards_[row] = r;
  }
  if (!available_.empty()) {
    mdp.backup_rewards_ = mdp.expected_rewards_;
    for (int64_t row = 0; row < num_rows; ++row) {
      if (!available_[row]) {
        mdp.backup_rewards_[row] = -std::numeric_limits<double>::infinity();
      }
    }
  }
  mdp.available_ = std::move(available_);
  mdp.terminal_ = std::move(terminal_);
  mdp.start_ = std::move(start_);
  mdp.state_names_ = std::move(state_names_);
  mdp.action_names_ = std::move(action_names_);
  mdp.grid_ = std::move(grid_);
  return mdp;
}

}  // namespace bellman
