#ifndef BELLMAN_ALGORITHMS_LEARNING_SIMULATION_H_
#define BELLMAN_ALGORITHMS_LEARNING_SIMULATION_H_

#include <cstdint>
#include <limits>
#include <span>
#include <string>

#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// Monte-Carlo simulation of a policy, judged against what the model says
// exactly.
//
// An episode starts at s_0 ~ rho and takes a_t ~ pi(.|s_t), s_{t+1} ~
// P(.|s_t, a_t) until it enters a terminal state or has taken `max_steps`
// steps. Its return is G = sum_{t < T} gamma^t r_t over the T steps it took.
// It succeeds when it is in a success state (the caller's flags: a lake's
// goal cells, or the terminal states of a model without declared goals) at
// some time t <= max_steps, the start included.
//
// Exact references, from the same model and policy:
//  - exact_value = rho . V^pi, the infinite-horizon value (sparse LU);
//  - exact_truncated_value = E[G], the expectation of what an episode
//    samples, by max_steps steps of the state distribution
//    d_{t+1} = d_t P_pi (the sampled mean is unbiased for it);
//    |exact_value - exact_truncated_value| <= gamma^max_steps ||V^pi||_inf,
//    which is truncation_bound;
//  - exact_success_probability, the probability of success as defined above,
//    by the same recursion with success states absorbing the mass that
//    reaches them.
// Both recursions stop early once what the steps left can add is below
// 2^-60 of the value's scale (and of the probability): a limit of 2^31 steps
// costs what the episodes' own length costs. An episode in a state from which
// pi can neither end nor succeed stops once its discount leaves less than
// that to add to its return, and counts as run to the limit (truncated,
// max_steps steps).
// The interval of the mean return is the normal one, mean +- z s / sqrt(n)
// (s the sample standard deviation, z the normal quantile of the
// confidence): asymptotic, so its coverage is the confidence level up to the
// central limit theorem's error (tested over many seeds in
// simulation_test.cc). The success rate's is Wilson's score interval, which
// stays inside [0, 1] and holds up for rates near 0 or 1.
struct SimulationOptions {
  double gamma = 0.9;  // in [0, 1]; 1 only where V^pi is finite
  int64_t episodes = 1000;
  int max_steps = 1000;
  double confidence = 0.95;  // in (0, 1)
  uint64_t seed = 1;

  bool IsValid(std::string* error) const;
};

// An interval around an estimate.
struct Estimate {
  double value = std::numeric_limits<double>::quiet_NaN();
  double lower = std::numeric_limits<double>::quiet_NaN();
  double upper = std::numeric_limits<double>::quiet_NaN();

  bool Contains(double x) const { return lower <= x && x <= upper; }
};

struct SimulationResult {
  int64_t episodes = 0;
  int64_t successes = 0;
  Estimate success_rate;  // Wilson
  double exact_success_probability = std::numeric_limits<double>::quiet_NaN();
  Estimate mean_return;  // normal
  double return_standard_deviation = std::numeric_limits<double>::quiet_NaN();
  double exact_truncated_value = std::numeric_limits<double>::quiet_NaN();
  double exact_value = std::numeric_limits<double>::quiet_NaN();
  double truncation_bound = std::numeric_limits<double>::quiet_NaN();
  double mean_steps = std::numeric_limits<double>::quiet_NaN();
  // Episodes stopped by max_steps before a terminal state.
  int64_t truncated = 0;
};

// Throws InvalidInput for invalid options, a policy that does not fit the
// model, `success_states` not one flag per state, or a gamma under which
// V^pi is not finite.
SimulationResult SimulatePolicy(const Mdp& mdp, const StochasticPolicy& policy,
                                std::span<const uint8_t> success_states,
                                const SimulationOptions& options);

// z with P(Z <= z) = p for a standard normal Z, p in (0, 1), to 1e-12.
double NormalQuantile(double p);

// Wilson's score interval of `successes` out of `trials` (> 0) at the
// normal quantile z.
Estimate WilsonInterval(int64_t successes, int64_t trials, double z);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_LEARNING_SIMULATION_H_
