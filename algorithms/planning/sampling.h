#ifndef BELLMAN_ALGORITHMS_PLANNING_SAMPLING_H_
#define BELLMAN_ALGORITHMS_PLANNING_SAMPLING_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bellman/mdp/base/random.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// One trajectory tau = {s_1, a_1, r_1, s_2, ...} of at most H steps, the
// course's section 2.1 with 0-based time: step t took action actions[t] in
// states[t] and was paid rewards[t], the reward r(s, a, s') of the transition
// actually sampled (its mean is r(s, a)). The episode ends after H steps or on
// entering a terminal state (terminated = true); the terminal state itself is
// not a step, since nothing is chosen or paid there.
struct Episode {
  std::vector<int> states;
  std::vector<int> actions;
  std::vector<double> rewards;
  bool terminated = false;

  int length() const { return static_cast<int>(states.size()); }
};

// Samples s_1 ~ rho, then a_t ~ pi(.|s_t) and s_{t+1} ~ P(.|s_t, a_t), for at
// most `horizon` (> 0) steps. A start state that is terminal gives an empty,
// terminated episode. Only the policy's shape is checked (CheckPolicyFits):
// validating its rows is O(S*A), which a training loop sampling thousands of
// episodes does once, not per episode.
Episode SampleEpisode(const Mdp& mdp, const StochasticPolicy& policy,
                      int horizon, Rng& rng);
Episode SampleEpisode(const Mdp& mdp, const DeterministicPolicy& policy,
                      int horizon, Rng& rng);
// The same into *episode, reusing its storage (the same draws, so the same
// episode as SampleEpisode for the same rng state).
void SampleEpisodeInto(const Mdp& mdp, const StochasticPolicy& policy,
                       int horizon, Rng& rng, Episode* episode);
// The same from a given first state instead of rho.
Episode SampleEpisodeFrom(const Mdp& mdp, const StochasticPolicy& policy,
                          int start_state, int horizon, Rng& rng);

// R(tau) = sum_t r_t.
double TotalReturn(const Episode& episode);
// sum_t gamma^t r_t.
double DiscountedReturn(const Episode& episode, double gamma);
// G_t = sum_{i >= t} gamma^(i - t) r_i for every step t (gamma = 1: the
// course's reward-to-go, eq. 5). Written into `to_go`, resized to the length.
void RewardToGo(const Episode& episode, double gamma,
                std::vector<double>* to_go);

// One observed transition (s, a, r, s'); done when s' is terminal, so that a
// bootstrapped target uses 0 for V(s').
struct Transition {
  int32_t state = 0;
  int32_t action = 0;
  double reward = 0.0;
  int32_t next_state = 0;
  bool done = false;
};

// A replay buffer (Lin 1992): the last `capacity` transitions added, oldest
// overwritten first, sampled uniformly with replacement.
class ReplayBuffer {
 public:
  // Throws InvalidInput for a capacity of 0.
  explicit ReplayBuffer(size_t capacity);

  void Add(const Transition& transition);
  size_t size() const { return transitions_.size(); }
  size_t capacity() const { return capacity_; }
  bool empty() const { return transitions_.empty(); }
  // Storage order, which is insertion order until the buffer wraps.
  const Transition& operator[](size_t i) const { return transitions_[i]; }
  const std::vector<Transition>& transitions() const { return transitions_; }

  // One transition drawn uniformly; the buffer must not be empty.
  const Transition& Sample(Rng& rng) const {
    return transitions_[UniformIndex(rng, transitions_.size())];
  }

 private:
  size_t capacity_;
  size_t next_ = 0;  // the slot the next Add overwrites once full
  std::vector<Transition> transitions_;
};

// Runs `policy` from rho and adds `count` transitions to `buffer`: an episode
// restarts from rho after entering a terminal state or after `horizon` steps.
// Throws InvalidInput when rho puts no mass on a non-terminal state.
void CollectTransitions(const Mdp& mdp, const StochasticPolicy& policy,
                        int64_t count, int horizon, Rng& rng,
                        ReplayBuffer* buffer);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_PLANNING_SAMPLING_H_
