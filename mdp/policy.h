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
// `mdp`.
void ValidatePolicy(const Mdp& mdp, const DeterministicPolicy& policy);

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

  // Throws InvalidInput unless the shape fits `mdp` and every row is a
  // distribution within `tolerance`.
  void Validate(const Mdp& mdp, double tolerance = 1e-9) const;

 private:
  int num_states_;
  int num_actions_;
  std::vector<double> pi_s_a_;
};

// The most likely action of each state, ties to the lowest index: a
// stochastic policy drawn as arrows, or compared with a deterministic one.
DeterministicPolicy MostLikelyActions(const StochasticPolicy& policy);

// Throws InvalidInput unless `policy` has the model's numbers of states and
// actions: O(1), for loops that cannot afford Validate's O(S*A) each time.
void CheckPolicyFits(const Mdp& mdp, const StochasticPolicy& policy);

}  // namespace bellman

#endif  // BELLMAN_MDP_POLICY_H_
