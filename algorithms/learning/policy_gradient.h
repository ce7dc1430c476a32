#ifndef BELLMAN_ALGORITHMS_LEARNING_POLICY_GRADIENT_H_
#define BELLMAN_ALGORITHMS_LEARNING_POLICY_GRADIENT_H_

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/algorithms/planning/sampling.h"
#include "bellman/algorithms/planning/summary.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// Policy gradient for a finite horizon H (the course's section 2.1).
//
// Time. Steps are 0-based: step t = 0, ..., H-1 here is the course's step
// t + 1 = 1, ..., H, so its s_1 ~ rho is our states[0]. An episode ends after H
// steps or on entering a terminal state (see Episode in sampling.h).
//
// Objective. J(theta) = E[sum_{t<H} gamma^t r_t] with gamma = 1 by default,
// the course's undiscounted R(tau). gamma < 1 discounts every formula below
// the same way (reward-to-go and baselines at step t weigh gamma^t).
//
// Parameters. A softmax ("tabular logit") policy with one parameter per
// (s, a), stored like StochasticPolicy, S rows of A (index s*A + a):
//   pi(a|s) = exp(theta_sa) / sum_b exp(theta_sb),
//   d log pi(a|s) / d theta_s'b = [s' = s] ([b = a] - pi(b|s)),
// so each step's score touches row s_t only, in O(A).

// pi = softmax(theta) row by row, each row shifted by its maximum so that no
// exponential overflows. `theta_s_a` has S*A entries; `policy` is resized to
// fit. `availability`, empty or Mdp::availability() (by row a*S + s), limits
// each state's softmax to its available actions: the others get probability
// 0, so their scores and gradients are 0 and their parameters never move.
// Throws InvalidInput for a size mismatch or a non-finite parameter of an
// available action.
void SoftmaxPolicyInto(std::span<const double> theta_s_a, int num_states,
                       int num_actions, StochasticPolicy* policy,
                       std::span<const uint8_t> availability = {});
StochasticPolicy SoftmaxPolicy(std::span<const double> theta_s_a,
                               int num_states, int num_actions,
                               std::span<const uint8_t> availability = {});

// Everything the model says about one policy over the horizon.
struct ExactPolicyGradient {
  int horizon = 0;
  double gamma = 1.0;
  // J = sum_s rho(s) V_0(s).
  double objective = 0.0;
  // dJ/dtheta_sa = sum_t gamma^t d_t(s) pi(a|s) (Q_t(s,a) - V_t(s)), S*A
  // (index s*A + a).
  std::vector<double> gradient_s_a;
  // V_t(s) = E[sum_{i=t}^{H-1} gamma^(i-t) r_i | s_t = s], the value to go
  // with H - t steps left, for t = 0..H-1 (index t*S + s); 0 on terminals.
  std::vector<double> values_t_s;
  // d_t(s) = P(s_t = s), t = 0..H-1 (index t*S + s). Mass that has entered a
  // terminal state is no longer counted (the episode has ended), so a row
  // sums to the probability of still running at step t.
  std::vector<double> state_distribution_t_s;
};

// Forward over the horizon for d_t, backward for V_t and Q_t, on the sparse
// model (rows a*S + s): O(H * entries) time, O(H * S) memory. Throws
// InvalidInput for horizon <= 0, gamma outside (0, 1], or a policy that does
// not fit.
ExactPolicyGradient ComputeExactPolicyGradient(const Mdp& mdp,
                                               const StochasticPolicy& policy,
                                               int horizon, double gamma = 1.0);

// The finite-horizon optimum by backward induction, V*_t = max_a Q*_t from
// V*_H = 0: the best J any (time-dependent) policy reaches in H steps.
struct FiniteHorizonOptimum {
  double objective = 0.0;      // sum_s rho(s) V*_0(s)
  std::vector<double> values;  // V*_0 by state
};
FiniteHorizonOptimum ComputeFiniteHorizonOptimum(const Mdp& mdp, int horizon,
                                                 double gamma = 1.0);

// The Monte-Carlo estimators of grad J over K sampled episodes.
enum class GradientEstimator {
  // Eq. 3: sum_t grad log pi(a_t|s_t) R(tau).
  kFullReturn,
  // Eq. 5: sum_t grad log pi(a_t|s_t) sum_{i>=t} r_i (the reward-to-go).
  kRewardToGo,
  // Eq. 10: sum_t grad log pi(a_t|s_t) (sum_{i>=t} r_i - b(t, s_t)).
  kBaseline,
};
// "full-return", "reward-to-go", "baseline".
const char* GradientEstimatorName(GradientEstimator estimator);
// Throws InvalidInput listing the valid names.
GradientEstimator ParseGradientEstimator(std::string_view name);
std::vector<std::string> GradientEstimatorNames();

// The baseline b(t, s) of eq. 10: a view of values owned by the caller, which
// must outlive it. Any b that does not depend on the action leaves the
// estimator unbiased (eq. 7).
class Baseline {
 public:
  // b = 0: eq. 10 becomes eq. 5.
  Baseline() = default;
  // A state-only V(s), S values (a learned value function, say).
  static Baseline StateValues(std::span<const double> values_s) {
    return Baseline(values_s, 0);
  }
  // A time-dependent V_t(s), H*S values with row t for step t, e.g.
  // ExactPolicyGradient::values_t_s (the exact V_t^pi).
  static Baseline TimeValues(std::span<const double> values_t_s,
                             int num_states) {
    return Baseline(values_t_s, num_states);
  }

  double operator()(int t, int s) const {
    return values_.empty() ? 0.0
                           : values_[static_cast<size_t>(t) * time_stride_ + s];
  }
  // Throws InvalidInput unless the values fit `num_states` and `horizon`.
  void Check(int num_states, int horizon) const;

 private:
  Baseline(std::span<const double> values, int time_stride)
      : values_(values), time_stride_(time_stride) {}
  std::span<const double> values_;
  int time_stride_ = 0;
};

// One estimator over K episodes. Writing g_k for the estimate from episode k
// alone (a vector over (s, a)), the estimate is their mean and the variance is
// their per-component sample variance (denominator K - 1), so the variance of
// the mean is variance / K and its standard error sqrt(variance / K).
struct GradientEstimate {
  GradientEstimator estimator = GradientEstimator::kBaseline;
  int episodes = 0;
  std::vector<double> mean_s_a;      // (1/K) sum_k g_k
  std::vector<double> variance_s_a;  // sum_k (g_k - mean)^2 / (K - 1)
  // sum of variance_s_a: the trace of the covariance of g_k, which is
  // E||g_k - E g_k||^2; one number to compare estimators by.
  double total_variance = 0.0;
};

// The estimator on given episodes (sampled under `policy` with a horizon of at
// least their length), so that several estimators can be compared on the same
// ones. `episodes` needs K >= 2 for a variance. Time O(sum of lengths * A).
// Throws InvalidInput for fewer than 2 episodes, a policy that does not fit,
// or a baseline that does not fit the longest episode.
GradientEstimate EstimatePolicyGradient(const Mdp& mdp,
                                        const StochasticPolicy& policy,
                                        std::span<const Episode> episodes,
                                        GradientEstimator estimator,
                                        const Baseline& baseline = {},
                                        double gamma = 1.0);

// A baseline learned by TD from `episodes`, for the steps of other episodes:
// LSTD (algorithms/learning/td.h) with tabular features on the episodes'
// transitions, so f(s) is the empirical TD fixed point of each state visited
// and 0 for the others and the terminal states. TD needs a discount below 1:
// gamma itself if gamma < 1, else 1 - 1/horizon, whose effective horizon 1/(1 -
// gamma) is the episode's. Why this is sound:
//  - Unbiased whatever it learns: eq. 10 stays unbiased for any b(s) that is
//    independent of the episodes it is applied to (eq. 7), so the values must
//    come from other episodes (training uses the previous step's; a value
//    learned from an episode's own transitions would correlate with its
//    actions and bias the estimate).
//  - Its quality only sets the variance: the best b is close to E[G_t | s_t],
//    which the TD fixed point approximates for steps far from the horizon
//    (V_t of a finite horizon depends on t, a state-only b cannot).
// The last step of an episode cut by the horizon is left out (its next state
// is unknown and the return there stops); an episode that enters a terminal
// state ends with a done transition, whose next state TD never reads.
// Returns S zeros for episodes without a transition.
std::vector<double> LearnTdBaseline(const Mdp& mdp,
                                    std::span<const Episode> episodes,
                                    int horizon, double gamma = 1.0);

// Where the baseline of eq. 10 comes from during training.
enum class BaselineSource {
  kNone,         // b = 0
  kExact,        // V_t^pi of the current policy, from the model
  kStateValues,  // PolicyGradientOptions::state_baseline, fixed
  // LearnTdBaseline on the previous step's episodes (b = 0 at the first
  // step): a baseline from samples alone, a step behind the policy.
  kTd,
};
// "none", "exact", "state-values", "td".
const char* BaselineSourceName(BaselineSource source);
std::vector<std::string> BaselineSourceNames();
// Throws InvalidInput listing the valid names.
BaselineSource ParseBaselineSource(std::string_view name);

// How the estimate g becomes a step. Each is g times a positive diagonal
// matrix, so each ascends J in expectation (the per-state ratios below use the
// step's own episodes, a ratio estimate: slightly biased, consistent).
enum class Ascent {
  // theta += step * g: the course's plain gradient ascent.
  kPlain,
  // Each state's row divided by its visits per episode, n_s / K (rows of
  // unvisited states are 0 and stay so). The plain gradient weighs state s by
  // how often pi visits it, so states far from the start learn slowly.
  kPerVisit,
  // kPerVisit and then each entry divided by pi(a|s): for this softmax the
  // Fisher information of state s is n_s (diag pi_s - pi_s pi_s^T) and its
  // rows of g sum to 0, so this is the natural gradient F^+ g (Kakade 2001),
  // an advantage estimate per (s, a). The plain gradient of an action is
  // proportional to pi(a|s), so an action dropped early is hard to pick up
  // again: on the 8x8 lake with -1 holes the plain and per-visit ascents
  // learn to wander safely near the start and stay there (J ~ 0, the
  // optimum 0.80 for H = 100), where this one leaves.
  kNatural,
};
// "plain", "per-visit", "natural".
const char* AscentName(Ascent ascent);
// Throws InvalidInput listing the valid names.
Ascent ParseAscent(std::string_view name);
std::vector<std::string> AscentNames();

struct PolicyGradientOptions {
  int horizon = 100;
  double gamma = 1.0;  // in (0, 1]
  // The defaults train the 8x8 lake (H = 100) to within 5% of its
  // finite-horizon optimum for every seed measured (bench/README.md; the best
  // stationary policy is 1.7% below it, a policy that may depend on t being
  // needed for the rest). What limits training there is not the noise of the
  // last steps (a decaying step size only slows it) but two things earlier:
  // from the uniform policy a few noisy steps can make the policy stay safely
  // near the start (J ~ 0, far from the goal), and the climb from there to
  // the optimum is slow. step_limit prevents the first, and 40 episodes over
  // 12000 steps give the second its time (with 30 episodes or 6000 steps
  // some seeds end 5-25% below).
  int episodes_per_step = 40;
  int iterations = 12000;
  // Step n (from 0) ascends by step_size / (1 + step_decay * n).
  double step_size = 0.1;
  double step_decay = 0.0;
  Ascent ascent = Ascent::kNatural;
  // Ascent::kNatural divides by max(pi(a|s), this), which bounds the step of
  // an action the policy has all but dropped.
  double probability_floor = 0.02;
  // Each parameter moves by at most this much per step (0: no limit), a
  // trust region in the logits: pi(a|s) changes by a factor of at most
  // exp(2 step_limit) a step. Clipping each component keeps its sign, so the
  // step still ascends in expectation. Why it is needed: the natural step of
  // a state seen once in a batch is that visit's (G_t - b) / pi(a|s) times
  // step_size K / n_s, several units of logit after an early fall into a
  // hole, which can make the policy near-deterministic from a single sample;
  // the near-deterministic policies that avoid holes near the start are
  // where a run stalls (they seldom reach the goal, so the gradient that
  // would lead out is seldom seen).
  double step_limit = 0.3;
  GradientEstimator estimator = GradientEstimator::kBaseline;
  BaselineSource baseline = BaselineSource::kExact;
  // S values for BaselineSource::kStateValues; must outlive the run.
  std::span<const double> state_baseline;
  // Record the exact J of the policy in the learning curve every this many
  // iterations (and at the last); 0: never, for models too large to analyse.
  int exact_objective_every = 1;
  uint64_t seed = 1;
  // Called after the steps 1, ..., iterations that are multiples of
  // progress_every, with the steps done and the mean return of the last
  // step's episodes: for a progress line (algorithms never print). Empty: not
  // called.
  std::function<void(int steps_done, double estimated_objective)> on_progress;
  int progress_every = 100;

  // Checks what can be checked without the model.
  bool IsValid(std::string* error) const;
};

struct LearningCurvePoint {
  int iteration = 0;  // parameters after this many steps (0: the start)
  // Mean of sum_t gamma^t r_t over the step's episodes.
  double estimated_objective = 0.0;
  // The policy's exact J; NaN where not recorded.
  double exact_objective = 0.0;
};

struct PolicyGradientResult {
  std::vector<double> theta_s_a;  // the final parameters
  StochasticPolicy policy{0, 0};  // softmax(theta_s_a)
  double exact_objective = 0.0;   // J of `policy`; NaN if not recorded
  // One point per step (estimated J from the episodes of that step, at the
  // parameters before it), then one for the final parameters with no
  // estimate (NaN).
  std::vector<LearningCurvePoint> learning_curve;
  // iterations = steps taken; termination kConverged, as the stopping rule is
  // the iteration count alone (it says nothing of the gap to the optimum,
  // which the learning curve shows), or kDiverged when a step left theta
  // not finite (a step size too large with no step limit): the run stops
  // there, `policy` is the last finite one and exact_objective is NaN;
  // seconds of the whole run.
  Summary summary;
};

// Gradient ascent theta <- theta + step_n * g from theta = `initial_theta_s_a`
// (empty: 0, the uniform policy), g from `episodes_per_step` fresh episodes per
// step, seeded. Throws InvalidInput for invalid options, a baseline or
// initial parameters that do not fit the model, or rewards whose gradient
// sums could overflow: CheckValueRange over the horizon with room for the 2 H
// K values an estimate adds up (the exact gradient and the optimum check the
// returns alone, EstimatePolicyGradient its episodes' longest length).
PolicyGradientResult TrainPolicyGradient(
    const Mdp& mdp, const PolicyGradientOptions& options,
    std::span<const double> initial_theta_s_a = {});

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_LEARNING_POLICY_GRADIENT_H_
