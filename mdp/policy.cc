#include "bellman/mdp/policy.h"

#include <cmath>
#include <numeric>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {

namespace {

void CheckActionsInRange(const DeterministicPolicy& policy, int num_actions) {
  for (size_t s = 0; s < policy.size(); ++s) {
    if (policy[s] < 0 || policy[s] >= num_actions) {
      throw InvalidInput(internal::StrFormat(
          "policy: state %zu has action %d, out of range [0, %d)", s, policy[s],
          num_actions));
    }
  }
}

}  // namespace

void ValidatePolicy(const Mdp& mdp, const DeterministicPolicy& policy) {
  if (static_cast<int>(policy.size()) != mdp.num_states()) {
    throw InvalidInput(
        internal::StrFormat("policy has %zu actions for %d states",
                            policy.size(), mdp.num_states()));
  }
  CheckActionsInRange(policy, mdp.num_actions());
  if (!mdp.has_unavailable_actions()) return;
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (!mdp.is_available(s, policy[s])) {
      throw InvalidInput(internal::StrFormat(
          "policy: state %d has action %d, which is not available in that "
          "state",
          s, policy[s]));
    }
  }
}

DeterministicPolicy FirstAvailableActions(const Mdp& mdp) {
  DeterministicPolicy policy(mdp.num_states(), 0);
  if (!mdp.has_unavailable_actions()) return policy;
  for (int s = 0; s < mdp.num_states(); ++s) {
    policy[s] = mdp.first_available_action(s);
  }
  return policy;
}

ActionSets::ActionSets(const Mdp& mdp) : all_(mdp.num_actions()) {
  std::iota(all_.begin(), all_.end(), 0);
  if (!mdp.has_unavailable_actions()) return;
  offsets_.reserve(mdp.num_states() + 1);
  offsets_.push_back(0);
  for (int s = 0; s < mdp.num_states(); ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      if (mdp.is_available(s, a)) actions_.push_back(a);
    }
    offsets_.push_back(static_cast<int64_t>(actions_.size()));
  }
}

StochasticPolicy UniformOverAvailableActions(const Mdp& mdp) {
  StochasticPolicy policy(mdp.num_states(), mdp.num_actions());
  if (!mdp.has_unavailable_actions()) return policy;
  for (int s = 0; s < mdp.num_states(); ++s) {
    const std::vector<int> actions = mdp.available_actions(s);
    std::span<double> row = policy.mutable_row(s);
    for (double& p : row) p = 0.0;
    for (const int a : actions) row[a] = 1.0 / actions.size();
  }
  return policy;
}

StochasticPolicy::StochasticPolicy(int num_states, int num_actions)
    : num_states_(num_states),
      num_actions_(num_actions),
      pi_s_a_(static_cast<size_t>(num_states) * num_actions,
              1.0 / num_actions) {}

StochasticPolicy StochasticPolicy::FromDeterministic(
    const DeterministicPolicy& policy, int num_actions) {
  CheckActionsInRange(policy, num_actions);
  StochasticPolicy result(static_cast<int>(policy.size()), num_actions);
  for (int s = 0; s < result.num_states(); ++s) {
    std::span<double> row = result.mutable_row(s);
    for (double& p : row) p = 0.0;
    row[policy[s]] = 1.0;
  }
  return result;
}

int StochasticPolicy::Sample(int s, Rng& rng) const {
  return SampleIndex(row(s).data(), num_actions_, rng);
}

DeterministicPolicy MostLikelyActions(const StochasticPolicy& policy) {
  DeterministicPolicy actions(policy.num_states(), 0);
  for (int s = 0; s < policy.num_states(); ++s) {
    const std::span<const double> pi = policy.row(s);
    for (int a = 1; a < policy.num_actions(); ++a) {
      if (pi[a] > pi[actions[s]]) actions[s] = a;
    }
  }
  return actions;
}

void CheckPolicyFits(const Mdp& mdp, const StochasticPolicy& policy) {
  if (policy.num_states() != mdp.num_states() ||
      policy.num_actions() != mdp.num_actions()) {
    throw InvalidInput(
        internal::StrFormat("policy is %d states x %d actions, the MDP %d x %d",
                            policy.num_states(), policy.num_actions(),
                            mdp.num_states(), mdp.num_actions()));
  }
}

void StochasticPolicy::Validate(const Mdp& mdp, double tolerance) const {
  CheckPolicyFits(mdp, *this);
  for (int s = 0; s < num_states_; ++s) {
    double sum = 0.0;
    for (int a = 0; a < num_actions_; ++a) {
      const double p = probability(s, a);
      if (!std::isfinite(p) || p < 0.0) {
        throw InvalidInput(internal::StrFormat(
            "policy: state %d, action %d has probability %s", s, a,
            internal::FormatNumber(p).c_str()));
      }
      if (p > 0.0 && !mdp.is_available(s, a)) {
        throw InvalidInput(internal::StrFormat(
            "policy: state %d gives probability %s to action %d, which is "
            "not available in that state",
            s, internal::FormatNumber(p).c_str(), a));
      }
      sum += p;
    }
    if (!(std::abs(sum - 1.0) <= tolerance)) {
      throw InvalidInput(
          internal::StrFormat("policy: state %d probabilities sum to %s, not 1",
                              s, internal::FormatNumber(sum).c_str()));
    }
  }
}

}  // namespace bellman
