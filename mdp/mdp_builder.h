#ifndef BELLMAN_MDP_MDP_BUILDER_H_
#define BELLMAN_MDP_MDP_BUILDER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "bellman/mdp/mdp.h"

namespace bellman {

// Collects (s, a, s', p, r) outcomes and turns them into a validated Mdp.
//
//   MdpBuilder builder(/*num_states=*/2, /*num_actions=*/1);
//   builder.AddTransition(0, 0, 1, 1.0, /*reward=*/1.0);
//   builder.SetTerminal(1);
//   Mdp mdp = std::move(builder).Build();
//
// Outcomes of one (s, a) with the same s' are merged: probabilities add, and
// the reward becomes their probability-weighted mean, so r(s,a) is kept (a wall
// bump that lists "stay put" twice is one outcome). Outcomes with p = 0 are
// dropped.
//
// Build() checks that every available non-terminal (s, a) has outcomes whose
// probabilities sum to 1 within the row-sum tolerance (then rescales them to
// sum to 1 exactly), that terminal states have none, and that rho is a
// distribution; AddTransition checks indices and that p and r are finite and p
// >= 0. Each failure throws InvalidInput naming the state, the action and the
// offending value, prefixed by the context; a sum outside the row-sum
// tolerance throws its subclass ProbabilitySumError.
//
// Action sets: SetUnavailable(s, a) takes action a away from state s (see
// Mdp, "Action sets"). Build() then refuses outcomes given for that pair and a
// non-terminal state left with no available action; on a terminal state it
// has no effect, as a terminal state takes no action. A model in which every
// pair is available after this stores no mask.
//
// Memory: 12 bytes per outcome, 4 per (s, a) and 8 per state while building,
// when outcomes come in row order (all of action 0 by state, then action 1,
// ...) and every outcome into a state has the same reward (bit for bit; as on
// the lakes): they are then compacted in place, the arrays become the model's,
// and the rewards stay one per state (EntryRewards). The first outcome whose
// reward differs from an earlier one's into the same state turns the rewards
// into 8 bytes per outcome; outcomes out of row order cost 4 more bytes per
// outcome and one more copy. Reserve() avoids regrowth.
class MdpBuilder {
 public:
  MdpBuilder(int num_states, int num_actions);

  void Reserve(int64_t num_outcomes);
  void AddTransition(int s, int a, int next_state, double probability,
                     double reward);
  void SetTerminal(int s);
  // Allocates the mask (S*A bytes) on the first call.
  void SetUnavailable(int s, int a);

  // Default: all mass on state 0.
  void SetStartDistribution(std::vector<double> start);
  void SetStartState(int s);

  // Only states 0 .. count - 1 are the world's (Mdp::num_shown_states); Build()
  // checks that every later one is terminal with no start mass, and that the
  // grid, if any, covers the shown states. Default: all states are shown.
  void SetNumShownStates(int count);

  void SetStateNames(std::vector<std::string> names);
  void SetActionNames(std::vector<std::string> names);
  // Build() checks it with GridLayout::IsValid against the shown states and
  // the actions.
  void SetGrid(GridLayout grid);

  // Largest accepted |sum_s' P(s'|s,a) - 1|. Default 1e-9: tight enough to
  // catch a typo, loose enough for probabilities printed with 10 or more
  // digits. At most 1e-3 (Fail beyond): rows within it are rescaled to sum
  // to 1.
  void SetRowSumTolerance(double tolerance);
  // Prefix of every error message, usually the file the model came from.
  void SetContext(std::string context);

  Mdp Build() &&;

  // Throws the error Build() gives unless `sum`, the probabilities of the
  // outcomes of (s, a), is 1 within the row-sum tolerance: for rows a reader
  // checks but does not add (a terminal state's listed self-loops).
  void CheckRowSum(int s, int a, double sum) const;

 private:
  [[noreturn]] void Fail(const std::string& message) const;
  [[noreturn]] void FailSum(const std::string& message) const;
  // Throws unless s and a are in range.
  void CheckPair(int s, int a) const;
  void RecordRowsOfOutcomes();
  void StoreRewardsPerOutcome();
  double RewardOfOutcome(size_t i) const {
    return rewards_per_outcome_ ? rewards_[i]
                                : reward_by_next_state_[next_states_[i]];
  }
  void SortIntoRowOrder();
  void CompactRows();
  void CheckActionSets();

  int num_states_;
  int num_shown_states_;
  int num_actions_;
  double row_sum_tolerance_ = 1e-9;
  std::string context_;
  // Entry r + 1 counts the outcomes of row r (= a*S + s) until CompactRows
  // turns the counts into CSR offsets.
  std::vector<int32_t> row_offsets_;
  int32_t last_row_ = 0;
  bool in_row_order_ = true;
  // The row of each outcome, kept only once outcomes have come out of row
  // order.
  std::vector<int32_t> row_of_outcome_;
  std::vector<int32_t> next_states_;
  std::vector<double> probabilities_;
  // The reward of every outcome into s' while they all agree (NaN: none yet),
  // until one disagrees; from then on rewards_ holds one per outcome.
  bool rewards_per_outcome_ = false;
  std::vector<double> reward_by_next_state_;
  std::vector<double> rewards_;
  int64_t reserved_outcomes_ = 0;
  std::vector<uint8_t> terminal_;
  // By row; empty until SetUnavailable is called.
  std::vector<uint8_t> available_;
  std::vector<double> start_;
  std::vector<std::string> state_names_;
  std::vector<std::string> action_names_;
  std::optional<GridLayout> grid_;
};

}  // namespace bellman

#endif  // BELLMAN_MDP_MDP_BUILDER_H_
