#include "bellman/algorithms/learning/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

// A tail below this fraction of the value's scale is below the rounding of
// the sums that came before it: stopping there leaves the printed answer as
// it is.
constexpr double kNegligibleTail = 0x1p-60;

// Flags of the states from which pi reaches a flagged state of `targets` with
// positive probability (those states included). O(states + entries).
std::vector<uint8_t> StatesThatReach(const Mdp& mdp,
                                     const StochasticPolicy& policy,
                                     std::vector<uint8_t> targets) {
  const int S = mdp.num_states();
  const std::span<const int32_t> offsets = mdp.row_offsets();
  const std::span<const int32_t> next = mdp.next_states();
  std::vector<int64_t> first(S + 1, 0);
  std::vector<int32_t> from;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int64_t> filled(first.begin(), first.end() - 1);
    for (int s = 0; s < S; ++s) {
      if (mdp.is_terminal(s)) continue;
      for (int a = 0; a < mdp.num_actions(); ++a) {
        if (policy.probability(s, a) == 0.0) continue;
        const int64_t row = mdp.row(s, a);
        for (int32_t k = offsets[row]; k < offsets[row + 1]; ++k) {
          if (pass == 0) {
            ++first[next[k] + 1];
          } else {
            from[filled[next[k]]++] = s;
          }
        }
      }
    }
    if (pass == 0) {
      for (int s = 0; s < S; ++s) first[s + 1] += first[s];
      from.resize(first[S]);
    }
  }
  std::vector<int> frontier;
  for (int s = 0; s < S; ++s) {
    if (targets[s]) frontier.push_back(s);
  }
  while (!frontier.empty()) {
    const int s = frontier.back();
    frontier.pop_back();
    for (int64_t k = first[s]; k < first[s + 1]; ++k) {
      if (!targets[from[k]]) {
        targets[from[k]] = 1;
        frontier.push_back(from[k]);
      }
    }
  }
  return targets;
}

// The exact references of SimulationResult: E[G] over max_steps steps and the
// probability of success, by pushing the state distribution through P_pi.
// `alive` is the mass of episodes still running; `searching` that of
// episodes that have not succeeded yet (the same on models whose success
// states are terminal), kept only where a success can still come. The push
// stops once what later steps can add is negligible: at most
// gamma^t x (mass running) x R x min(steps left, 1 / (1 - gamma)) to the
// value (R = max |r(s, a)| under pi) and the mass searching to the success
// probability. Every policy terminates at gamma = 1 (CheckDiscount), so the
// mass running decays there too.
void ForwardReferences(const Mdp& mdp, const StochasticPolicy& policy,
                       std::span<const uint8_t> success,
                       std::span<const uint8_t> can_succeed,
                       const SimulationOptions& options,
                       SimulationResult& result) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  const std::span<const int32_t> offsets = mdp.row_offsets();
  const std::span<const int32_t> next = mdp.next_states();
  const std::span<const double> p = mdp.probabilities();
  double largest_reward = 0.0;
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) continue;
    for (int a = 0; a < A; ++a) {
      if (policy.probability(s, a) == 0.0) continue;
      largest_reward =
          std::max(largest_reward, std::abs(mdp.expected_reward(s, a)));
    }
  }
  std::vector<double> alive(mdp.start_distribution().begin(),
                            mdp.start_distribution().end());
  std::vector<double> searching = alive;
  std::vector<double> alive_next(S), searching_next(S);
  double succeeded = 0.0;
  for (int s = 0; s < S; ++s) {
    if (success[s]) {
      succeeded += searching[s];
      searching[s] = 0.0;
    }
  }
  double value = 0.0;
  double discount = 1.0;
  for (int t = 0; t < options.max_steps; ++t) {
    std::fill(alive_next.begin(), alive_next.end(), 0.0);
    std::fill(searching_next.begin(), searching_next.end(), 0.0);
    double reward = 0.0;
    for (int s = 0; s < S; ++s) {
      if (mdp.is_terminal(s) || (alive[s] == 0.0 && searching[s] == 0.0)) {
        continue;
      }
      for (int a = 0; a < A; ++a) {
        const double pi = policy.probability(s, a);
        if (pi == 0.0) continue;
        const int64_t row = mdp.row(s, a);
        reward += alive[s] * pi * mdp.expected_reward(s, a);
        for (int32_t k = offsets[row]; k < offsets[row + 1]; ++k) {
          alive_next[next[k]] += alive[s] * pi * p[k];
          searching_next[next[k]] += searching[s] * pi * p[k];
        }
      }
    }
    value += discount * reward;
    discount *= options.gamma;
    double running = 0.0;
    double unsettled = 0.0;
    for (int s = 0; s < S; ++s) {
      if (success[s]) {
        succeeded += searching_next[s];
        searching_next[s] = 0.0;
      } else if (!can_succeed[s]) {
        searching_next[s] = 0.0;
      }
      if (!mdp.is_terminal(s)) {
        running += alive_next[s];
        unsettled += searching_next[s];
      }
    }
    alive.swap(alive_next);
    searching.swap(searching_next);
    const double steps_left = static_cast<double>(options.max_steps - t - 1);
    const double horizon =
        options.gamma < 1.0 ? std::min(steps_left, 1.0 / (1.0 - options.gamma))
                            : steps_left;
    const double value_tail = discount * running * largest_reward * horizon;
    if (value_tail <= kNegligibleTail * (std::abs(value) + largest_reward) &&
        unsettled <= kNegligibleTail) {
      break;
    }
  }
  result.exact_truncated_value = value;
  result.exact_success_probability = succeeded;
}

}  // namespace

bool SimulationOptions::IsValid(std::string* error) const {
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    *error = "gamma must be in [0, 1], got " + internal::FormatNumber(gamma);
    return false;
  }
  if (episodes < 2) {
    *error = internal::StrFormat(
        "a confidence interval needs at least 2 episodes, got %lld",
        static_cast<long long>(episodes));
    return false;
  }
  if (max_steps < 1) {
    *error =
        internal::StrFormat("the step limit must be >= 1, got %d", max_steps);
    return false;
  }
  if (!(confidence > 0.0 && confidence < 1.0)) {
    *error = "the confidence must be in (0, 1), got " +
             internal::FormatNumber(confidence);
    return false;
  }
  return true;
}

double NormalQuantile(double p) {
  // Bisection on the CDF, 0.5 erfc(-z / sqrt 2): 100 halvings of [-40, 40]
  // leave an interval far below 1e-12, and it needs no tabled constants.
  double low = -40.0;
  double high = 40.0;
  for (int k = 0; k < 100; ++k) {
    const double mid = 0.5 * (low + high);
    if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p) {
      low = mid;
    } else {
      high = mid;
    }
  }
  return 0.5 * (low + high);
}

Estimate WilsonInterval(int64_t successes, int64_t trials, double z) {
  const double n = static_cast<double>(trials);
  const double rate = static_cast<double>(successes) / n;
  const double z2 = z * z;
  const double centre = (rate + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z / (1.0 + z2 / n) *
                      std::sqrt(rate * (1.0 - rate) / n + z2 / (4.0 * n * n));
  return {rate, std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

SimulationResult SimulatePolicy(const Mdp& mdp, const StochasticPolicy& policy,
                                std::span<const uint8_t> success_states,
                                const SimulationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  CheckPolicyFits(mdp, policy);
  if (static_cast<int>(success_states.size()) != mdp.num_states()) {
    throw InvalidInput(
        internal::StrFormat("%zu success flags for a model of %d states",
                            success_states.size(), mdp.num_states()));
  }
  const EvaluationResult exact =
      EvaluatePolicyExact(mdp, policy, options.gamma);
  if (!exact.summary.answered()) {
    throw InvalidInput("the exact value of the policy: " +
                       exact.summary.message);
  }
  SimulationResult result;
  result.episodes = options.episodes;
  double largest = 0.0;
  result.exact_value = 0.0;
  for (int s = 0; s < mdp.num_states(); ++s) {
    result.exact_value += mdp.start_distribution()[s] * exact.values[s];
    largest = std::max(largest, std::abs(exact.values[s]));
  }
  result.truncation_bound =
      std::pow(options.gamma, options.max_steps) * largest;
  std::vector<uint8_t> ends(success_states.begin(), success_states.end());
  const std::vector<uint8_t> can_succeed = StatesThatReach(mdp, policy, ends);
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_terminal(s)) ends[s] = 1;
  }
  // An episode in a state that can neither end nor succeed runs to the limit:
  // its outcome is known once the discount leaves nothing to add.
  const std::vector<uint8_t> can_end = StatesThatReach(mdp, policy, ends);
  ForwardReferences(mdp, policy, success_states, can_succeed, options, result);

  double largest_outcome = 0.0;
  for (const double r : mdp.rewards()) {
    largest_outcome = std::max(largest_outcome, std::abs(r));
  }
  const double tail_factor = options.gamma < 1.0
                                 ? largest_outcome / (1.0 - options.gamma)
                                 : std::numeric_limits<double>::infinity();

  Rng rng(options.seed);
  // Welford's running mean and sum of squared deviations: one pass, and no
  // cancellation when returns are large and alike.
  double mean = 0.0;
  double squares = 0.0;
  int64_t steps = 0;
  for (int64_t k = 0; k < options.episodes; ++k) {
    int s = mdp.SampleStartState(rng);
    bool succeeded = success_states[s] != 0;
    double episode_return = 0.0;
    double discount = 1.0;
    int t = 0;
    for (; t < options.max_steps && !mdp.is_terminal(s); ++t) {
      if (!can_end[s] &&
          discount * tail_factor <=
              kNegligibleTail * (std::abs(episode_return) + largest_outcome)) {
        t = options.max_steps;
        break;
      }
      const Outcome outcome = mdp.Step(s, policy.Sample(s, rng), rng);
      episode_return += discount * outcome.reward;
      discount *= options.gamma;
      s = outcome.next_state;
      succeeded = succeeded || success_states[s] != 0;
    }
    if (!mdp.is_terminal(s)) ++result.truncated;
    if (succeeded) ++result.successes;
    steps += t;
    const double delta = episode_return - mean;
    mean += delta / static_cast<double>(k + 1);
    squares += delta * (episode_return - mean);
  }
  const double n = static_cast<double>(options.episodes);
  const double z = NormalQuantile(0.5 + 0.5 * options.confidence);
  result.return_standard_deviation = std::sqrt(squares / (n - 1.0));
  const double half = z * result.return_standard_deviation / std::sqrt(n);
  result.mean_return = {mean, mean - half, mean + half};
  result.success_rate = WilsonInterval(result.successes, options.episodes, z);
  result.mean_steps = static_cast<double>(steps) / n;
  return result;
}

}  // namespace bellman
