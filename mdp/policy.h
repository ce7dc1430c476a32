#ifndef BELLMAN_MDP_POLICY_H_
#define BELLMAN_MDP_POLICY_H_

#include <span>
#include <vector>

#include "bellman/mdp/mdp.h"

namespace bellman {

// One action per state, indexed by state. Terminal states carry an action too
// (any: it is never used), so a policy is always num_states() long.
using DeterministicPolicy = std::vector<int>;

// Throws InvalidInput unless `policy` has one action in range per state of
// `mdp`, available in its state (Mdp::is_available; terminal states take any).
void ValidatePolicy(const Mdp& mdp, const DeterministicPolicy& policy);

// The lowest-index available action of every state: the planners' starting
// policy (action 0 everywhere when every action is available).
DeterministicPolicy FirstAvailableActions(const Mdp& mdp);

// pi(a|s) for every state: S rows of A probabilities, row-major (index s*A +
// a).
class StochasticPolicy {
 public:
  // The uniform policy.
  StochasticPolicy(int num_states, int num_actions);
  // All mass on policy[s]; throws InvalidInput for an action out of range.
  static StochasticPolicy FromDeterministic(const DeterministicPolicy& policy,
                                            int num_actions);

  int num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }
  double probability(int s, int a) const {
    return pi_s_a_[s * num_actions_ + a];
  }
  std::span<const double> row(int s) const {
    return {pi_s_a_.data() + static_cast<size_t>(s) * num_actions_,
            static_cast<size_t>(num_actions_)};
  }
  std::span<double> mutable_row(int s) {
    return {pi_s_a_.data() + static_cast<size_t>(s) * num_actions_,
            static_cast<size_t>(num_actions_)};
  }
  // a ~ pi(.|s).
  int Sample(int s, Rng& rng) const;

  // Throws InvalidInput unless the shape fits `mdp`, every row is a
  // distribution within `tolerance`, and no unavailable action has
  // probability above 0.
  void Validate(const Mdp& mdp, double tolerance = 1e-9) const;

 private:
  int num_states_;
  int num_actions_;
  std::vector<double> pi_s_a_;
};

// The available actions of every state as spans, for loops that draw or
// compare actions per step and cannot allocate a list each time. A model with
// every action available shares one list 0 .. A-1 among its states, so the
// view costs A ints; otherwise S + 1 offsets and one int per available pair.
// A terminal state lists every action.
class ActionSets {
 public:
  explicit ActionSets(const Mdp& mdp);
  std::span<const int> of(int s) const {
    if (offsets_.empty()) return all_;
    return {actions_.data() + offsets_[s],
            static_cast<size_t>(offsets_[s + 1] - offsets_[s])};
  }

 private:
  std::vector<int> all_;
  std::vector<int64_t> offsets_;
  std::vector<int> actions_;
};

// The uniform policy over each state's available actions (over all actions on
// a terminal state, which takes none).
StochasticPolicy UniformOverAvailableActions(const Mdp& mdp);

// The most likely action of each state, ties to the lowest index: a
// stochastic policy drawn as arrows, or compared with a deterministic one.
DeterministicPolicy MostLikelyActions(const StochasticPolicy& policy);

// Throws InvalidInput unless `policy` has the model's numbers of states and
// actions: O(1), for loops that cannot afford Validate's O(S*A) each time.
void CheckPolicyFits(const Mdp& mdp, const StochasticPolicy& policy);

}  // namespace bellman

#endif  // BELLMAN_MDP_POLICY_H_
