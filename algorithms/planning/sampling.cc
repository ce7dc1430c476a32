#include "bellman/algorithms/planning/sampling.h"

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

void CheckHorizon(int horizon) {
  if (horizon <= 0) {
    throw InvalidInput(
        internal::StrFormat("the horizon must be > 0, got %d", horizon));
  }
}

// Into *episode, reusing its storage: a training loop samples hundreds of
// thousands of episodes, and allocating each anew costs as much as sampling.
template <typename ChooseAction>
void SampleFrom(const Mdp& mdp, ChooseAction&& choose_action, int state,
                int horizon, Rng& rng, Episode* out) {
  Episode& episode = *out;
  episode.states.clear();
  episode.actions.clear();
  episode.rewards.clear();
  episode.terminated = false;
  if (mdp.is_terminal(state)) {
    episode.terminated = true;
    return;
  }
  for (int t = 0; t < horizon; ++t) {
    const int action = choose_action(state);
    const Outcome outcome = mdp.Step(state, action, rng);
    episode.states.push_back(state);
    episode.actions.push_back(action);
    episode.rewards.push_back(outcome.reward);
    if (outcome.done) {
      episode.terminated = true;
      break;
    }
    state = outcome.next_state;
  }
}

}  // namespace

Episode SampleEpisode(const Mdp& mdp, const StochasticPolicy& policy,
                      int horizon, Rng& rng) {
  Episode episode;
  SampleEpisodeInto(mdp, policy, horizon, rng, &episode);
  return episode;
}

void SampleEpisodeInto(const Mdp& mdp, const StochasticPolicy& policy,
                       int horizon, Rng& rng, Episode* episode) {
  CheckPolicyFits(mdp, policy);
  CheckHorizon(horizon);
  const int start = mdp.SampleStartState(rng);
  SampleFrom(
      mdp, [&](int s) { return policy.Sample(s, rng); }, start, horizon, rng,
      episode);
}

Episode SampleEpisode(const Mdp& mdp, const DeterministicPolicy& policy,
                      int horizon, Rng& rng) {
  if (static_cast<int>(policy.size()) != mdp.num_states()) {
    throw InvalidInput(internal::StrFormat(
        "a policy of %zu actions does not fit a model of %d states",
        policy.size(), mdp.num_states()));
  }
  CheckHorizon(horizon);
  const int start = mdp.SampleStartState(rng);
  Episode episode;
  SampleFrom(
      mdp, [&](int s) { return policy[s]; }, start, horizon, rng, &episode);
  return episode;
}

Episode SampleEpisodeFrom(const Mdp& mdp, const StochasticPolicy& policy,
                          int start_state, int horizon, Rng& rng) {
  CheckPolicyFits(mdp, policy);
  CheckHorizon(horizon);
  if (start_state < 0 || start_state >= mdp.num_states()) {
    throw InvalidInput(internal::StrFormat("start state %d is not in 0..%d",
                                           start_state, mdp.num_states() - 1));
  }
  Episode episode;
  SampleFrom(
      mdp, [&](int s) { return policy.Sample(s, rng); }, start_state, horizon,
      rng, &episode);
  return episode;
}

double TotalReturn(const Episode& episode) {
  double total = 0.0;
  for (const double reward : episode.rewards) total += reward;
  return total;
}

double DiscountedReturn(const Episode& episode, double gamma) {
  double total = 0.0;
  double discount = 1.0;
  for (const double reward : episode.rewards) {
    total += discount * reward;
    discount *= gamma;
  }
  return total;
}

void RewardToGo(const Episode& episode, double gamma,
                std::vector<double>* to_go) {
  const int length = episode.length();
  to_go->resize(length);
  double following = 0.0;
  for (int t = length - 1; t >= 0; --t) {
    following = episode.rewards[t] + gamma * following;
    (*to_go)[t] = following;
  }
}

ReplayBuffer::ReplayBuffer(size_t capacity) : capacity_(capacity) {
  if (capacity == 0) {
    throw InvalidInput("a replay buffer needs a capacity of at least 1");
  }
}

void ReplayBuffer::Add(const Transition& transition) {
  if (transitions_.size() < capacity_) {
    transitions_.push_back(transition);
    return;
  }
  transitions_[next_] = transition;
  next_ = next_ + 1 == capacity_ ? 0 : next_ + 1;
}

void CollectTransitions(const Mdp& mdp, const StochasticPolicy& policy,
                        int64_t count, int horizon, Rng& rng,
                        ReplayBuffer* buffer) {
  CheckPolicyFits(mdp, policy);
  CheckHorizon(horizon);
  if (count <= 0) {
    throw InvalidInput(
        internal::StrFormat("the number of transitions must be > 0, got %lld",
                            static_cast<long long>(count)));
  }
  double non_terminal_start_mass = 0.0;
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (!mdp.is_terminal(s))
      non_terminal_start_mass += mdp.start_distribution()[s];
  }
  if (non_terminal_start_mass == 0.0) {
    throw InvalidInput(
        "every start state is terminal: running the policy gives no "
        "transitions");
  }
  int state = mdp.SampleStartState(rng);
  int steps_in_episode = 0;
  for (int64_t n = 0; n < count; ++n) {
    while (mdp.is_terminal(state)) state = mdp.SampleStartState(rng);
    const int action = policy.Sample(state, rng);
    const Outcome outcome = mdp.Step(state, action, rng);
    buffer->Add(Transition{state, action, outcome.reward, outcome.next_state,
                           outcome.done});
    ++steps_in_episode;
    if (outcome.done || steps_in_episode == horizon) {
      state = mdp.SampleStartState(rng);
      steps_in_episode = 0;
    } else {
      state = outcome.next_state;
    }
  }
}

}  // namespace bellman
