#include "bellman/algorithms/learning/policy_gradient.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "bellman/algorithms/learning/td.h"
#include "bellman/algorithms/learning/value_function.h"
#include "bellman/algorithms/planning/backup.h"
#include "bellman/algorithms/planning/finite_horizon.h"
#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/name_table.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr auto kEstimatorNames = MakeNameTable<GradientEstimator>(
    "estimator", {{GradientEstimator::kFullReturn, "full-return"},
                  {GradientEstimator::kRewardToGo, "reward-to-go"},
                  {GradientEstimator::kBaseline, "baseline"}});

constexpr auto kBaselineSourceNames = MakeNameTable<BaselineSource>(
    "baseline", {{BaselineSource::kNone, "none"},
                 {BaselineSource::kExact, "exact"},
                 {BaselineSource::kStateValues, "state-values"},
                 {BaselineSource::kTd, "td"}});

constexpr auto kAscentNames =
    MakeNameTable<Ascent>("ascent", {{Ascent::kPlain, "plain"},
                                     {Ascent::kPerVisit, "per-visit"},
                                     {Ascent::kNatural, "natural"}});

void CheckHorizonAndDiscount(int horizon, double gamma) {
  if (horizon <= 0) {
    throw InvalidInput(
        internal::StrFormat("the horizon must be > 0, got %d", horizon));
  }
  if (!(gamma > 0.0 && gamma <= 1.0)) {
    throw InvalidInput("gamma must be in (0, 1], got " +
                       internal::FormatNumber(gamma));
  }
}

// The discount of LearnTdBaseline: TD needs one below 1.
double TdBaselineDiscount(int horizon, double gamma) {
  return gamma < 1.0 ? gamma : 1.0 - 1.0 / horizon;
}

// An estimate sums, for each (s, a), a return-to-go minus a baseline (two
// values) over the steps of an episode and then over the episodes, before it
// divides by their number: this many values' worth.
double EstimateHeadroom(int horizon, int episodes) {
  return 2.0 * horizon * episodes;
}

// V_t(s) for t = 0..H under `policy`, backward from V_H = 0, into H + 1 rows
// of `values_t_s` (index t*S + s); the extra row spares step H-1 a special
// case. Terminal rows of the model are empty, so V_t = 0 there.
void PolicyValuesInto(const internal::CsrView& model,
                      const StochasticPolicy& policy, int horizon, double gamma,
                      std::vector<double>* values_t_s) {
  const int S = model.num_states;
  const int A = model.num_actions;
  const size_t H = static_cast<size_t>(horizon);
  values_t_s->assign((H + 1) * S, 0.0);
  for (size_t t = H; t-- > 0;) {
    const double* v_next = values_t_s->data() + (t + 1) * S;
    double* v = values_t_s->data() + t * S;
    for (int a = 0; a < A; ++a) {
      for (int s = 0; s < S; ++s) {
        // An unavailable action has probability 0 and Q-value -infinity.
        const double pi = policy.probability(s, a);
        if (pi == 0.0) continue;
        v[s] += pi * model.ActionValue(model.row(s, a), v_next, gamma);
      }
    }
  }
}

}  // namespace

void SoftmaxPolicyInto(std::span<const double> theta_s_a, int num_states,
                       int num_actions, StochasticPolicy* policy,
                       std::span<const uint8_t> availability) {
  if (theta_s_a.size() !=
      static_cast<size_t>(num_states) * static_cast<size_t>(num_actions)) {
    throw InvalidInput(internal::StrFormat(
        "softmax policy: %zu parameters do not fit %d states x %d actions",
        theta_s_a.size(), num_states, num_actions));
  }
  if (!availability.empty() &&
      availability.size() != static_cast<size_t>(num_states) * num_actions) {
    throw InvalidInput(internal::StrFormat(
        "softmax policy: %zu availability flags do not fit %d states x %d "
        "actions",
        availability.size(), num_states, num_actions));
  }
  if (policy->num_states() != num_states ||
      policy->num_actions() != num_actions) {
    *policy = StochasticPolicy(num_states, num_actions);
  }
  const auto available = [&](int s, int a) {
    return availability.empty() ||
           availability[static_cast<size_t>(a) * num_states + s] != 0;
  };
  for (int s = 0; s < num_states; ++s) {
    const double* theta =
        theta_s_a.data() + static_cast<size_t>(s) * num_actions;
    double largest = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < num_actions; ++a) {
      if (available(s, a)) largest = std::max(largest, theta[a]);
    }
    if (!std::isfinite(largest)) {
      throw InvalidInput(internal::StrFormat(
          "softmax policy: a parameter of state %d is not finite", s));
    }
    std::span<double> pi = policy->mutable_row(s);
    double total = 0.0;
    for (int a = 0; a < num_actions; ++a) {
      // exp(theta - max) <= 1, and the largest term is exactly 1, so the sum
      // neither overflows nor vanishes.
      pi[a] = available(s, a) ? std::exp(theta[a] - largest) : 0.0;
      total += pi[a];
    }
    if (!std::isfinite(total)) {
      throw InvalidInput(internal::StrFormat(
          "softmax policy: a parameter of state %d is not finite", s));
    }
    for (int a = 0; a < num_actions; ++a) pi[a] /= total;
  }
}

StochasticPolicy SoftmaxPolicy(std::span<const double> theta_s_a,
                               int num_states, int num_actions,
                               std::span<const uint8_t> availability) {
  StochasticPolicy policy(num_states, num_actions);
  SoftmaxPolicyInto(theta_s_a, num_states, num_actions, &policy, availability);
  return policy;
}

ExactPolicyGradient ComputeExactPolicyGradient(const Mdp& mdp,
                                               const StochasticPolicy& policy,
                                               int horizon, double gamma) {
  CheckHorizonAndDiscount(horizon, gamma);
  CheckStageValueCount(horizon, mdp.num_states());
  CheckPolicyFits(mdp, policy);
  CheckValueRange(mdp, gamma, horizon);
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  const int A = model.num_actions;
  const size_t H = static_cast<size_t>(horizon);
  ExactPolicyGradient result;
  result.horizon = horizon;
  result.gamma = gamma;
  result.gradient_s_a.assign(static_cast<size_t>(S) * A, 0.0);
  // The row of V_H = 0 is dropped at the end.
  PolicyValuesInto(model, policy, horizon, gamma, &result.values_t_s);
  result.state_distribution_t_s.assign(H * S, 0.0);
  const std::span<const double> rho = mdp.start_distribution();
  std::copy(rho.begin(), rho.end(), result.state_distribution_t_s.begin());
  double discount = 1.0;
  for (size_t t = 0; t < H; ++t) {
    const double* d = result.state_distribution_t_s.data() + t * S;
    double* d_next = t + 1 < H
                         ? result.state_distribution_t_s.data() + (t + 1) * S
                         : nullptr;
    const double* v = result.values_t_s.data() + t * S;
    const double* v_next = v + S;
    for (int a = 0; a < A; ++a) {
      for (int s = 0; s < S; ++s) {
        const double pi = policy.probability(s, a);
        // Also skips an unavailable action, whose Q-value is -infinity.
        if (d[s] == 0.0 || pi == 0.0 || mdp.is_terminal(s)) continue;
        const int64_t row = model.row(s, a);
        // The policy gradient theorem over a finite horizon: the gradient of
        // J is sum_t gamma^t E_{s_t}[sum_a d pi(a|s_t) Q_t(s_t, a)], and
        // d pi(a|s) / d theta_sb = pi(a|s) ([a = b] - pi(b|s)) turns the sum
        // over a into pi(b|s) (Q_t(s, b) - V_t(s)).
        const double q = model.ActionValue(row, v_next, gamma);
        result.gradient_s_a[static_cast<size_t>(s) * A + a] +=
            discount * d[s] * pi * (q - v[s]);
        if (d_next == nullptr) continue;
        const double flow = d[s] * pi;
        for (int32_t k = model.offsets[row]; k < model.offsets[row + 1]; ++k) {
          d_next[model.next_states[k]] += flow * model.probabilities[k];
        }
      }
    }
    discount *= gamma;
  }
  result.values_t_s.resize(H * S);
  result.objective = 0.0;
  for (int s = 0; s < S; ++s) result.objective += rho[s] * result.values_t_s[s];
  return result;
}

FiniteHorizonOptimum ComputeFiniteHorizonOptimum(const Mdp& mdp, int horizon,
                                                 double gamma) {
  CheckHorizonAndDiscount(horizon, gamma);
  CheckStageValueCount(horizon, mdp.num_states());
  CheckValueRange(mdp, gamma, horizon);
  const internal::CsrView model(mdp);
  const int S = model.num_states;
  std::vector<double> v_next(S, 0.0);
  std::vector<double> v(S, 0.0);
  for (int t = horizon; t-- > 0;) {
    for (int s = 0; s < S; ++s) {
      v[s] = model.OptimalBackup(s, v_next.data(), gamma);
    }
    std::swap(v, v_next);
  }
  FiniteHorizonOptimum optimum;
  optimum.values = std::move(v_next);
  const std::span<const double> rho = mdp.start_distribution();
  for (int s = 0; s < S; ++s) optimum.objective += rho[s] * optimum.values[s];
  return optimum;
}

const char* GradientEstimatorName(GradientEstimator estimator) {
  return kEstimatorNames.Name(estimator);
}

std::vector<std::string> GradientEstimatorNames() {
  return kEstimatorNames.Names();
}

GradientEstimator ParseGradientEstimator(std::string_view name) {
  return kEstimatorNames.Parse(name);
}

void Baseline::Check(int num_states, int horizon) const {
  if (values_.empty()) return;
  const size_t needed = time_stride_ == 0
                            ? static_cast<size_t>(num_states)
                            : static_cast<size_t>(horizon) * num_states;
  if (time_stride_ != 0 && time_stride_ != num_states) {
    throw InvalidInput(internal::StrFormat(
        "a time-dependent baseline over %d states does not fit a model of %d "
        "states",
        time_stride_, num_states));
  }
  if (values_.size() < needed ||
      (time_stride_ == 0 && values_.size() != needed)) {
    throw InvalidInput(internal::StrFormat(
        "the baseline has %zu values; %zu are needed (%s)", values_.size(),
        needed,
        time_stride_ == 0 ? "one per state" : "one per state and step"));
  }
  for (const double value : values_) {
    if (!std::isfinite(value)) {
      throw InvalidInput("the baseline has a value that is not finite");
    }
  }
}

namespace {

// The scratch of an estimate, kept across the steps of a training run so that
// a step allocates nothing once the first has sized it.
struct EstimateWorkspace {
  std::vector<double> g_s_a;
  std::vector<uint8_t> visited;
  std::vector<int> visited_states;
  std::vector<int64_t> entry_index;
  std::vector<double> entry_value;
  std::vector<int64_t> entries_of_component;
  std::vector<double> weights;
};

void EstimatePolicyGradientInto(const Mdp& mdp, const StochasticPolicy& policy,
                                std::span<const Episode> episodes,
                                GradientEstimator estimator,
                                const Baseline& baseline, double gamma,
                                EstimateWorkspace* work,
                                GradientEstimate* estimate) {
  CheckPolicyFits(mdp, policy);
  CheckHorizonAndDiscount(1, gamma);
  const int K = static_cast<int>(episodes.size());
  if (K < 2) {
    throw InvalidInput(internal::StrFormat(
        "a gradient estimate with a variance needs at least 2 episodes, got %d",
        K));
  }
  int longest = 1;
  for (const Episode& episode : episodes) {
    longest = std::max(longest, episode.length());
  }
  if (estimator == GradientEstimator::kBaseline) {
    baseline.Check(mdp.num_states(), longest);
  }
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  estimate->estimator = estimator;
  estimate->episodes = K;
  estimate->mean_s_a.assign(static_cast<size_t>(S) * A, 0.0);
  estimate->variance_s_a.assign(static_cast<size_t>(S) * A, 0.0);
  estimate->total_variance = 0.0;

  // g_k is sparse (the rows of the states episode k visited), so each one is
  // accumulated in a dense scratch row set, then kept as (index, value) pairs
  // for the second pass of a two-pass variance (no cancellation of
  // sum g^2 - K mean^2).
  std::vector<double>& g_s_a = work->g_s_a;
  std::vector<uint8_t>& visited = work->visited;
  std::vector<int>& visited_states = work->visited_states;
  std::vector<int64_t>& entry_index = work->entry_index;
  std::vector<double>& entry_value = work->entry_value;
  std::vector<int64_t>& entries_of_component = work->entries_of_component;
  std::vector<double>& weights = work->weights;
  g_s_a.assign(static_cast<size_t>(S) * A, 0.0);
  visited.assign(S, 0);
  visited_states.clear();
  entry_index.clear();
  entry_value.clear();
  entries_of_component.assign(static_cast<size_t>(S) * A, 0);
  for (const Episode& episode : episodes) {
    const int length = episode.length();
    // weights[t] multiplies the score of step t.
    RewardToGo(episode, gamma, &weights);
    double discount = 1.0;
    if (estimator == GradientEstimator::kFullReturn) {
      const double total = length > 0 ? weights[0] : 0.0;
      std::fill(weights.begin(), weights.end(), total);
    } else {
      for (int t = 0; t < length; ++t) {
        const double b = estimator == GradientEstimator::kBaseline
                             ? baseline(t, episode.states[t])
                             : 0.0;
        weights[t] = discount * (weights[t] - b);
        discount *= gamma;
      }
    }
    for (int t = 0; t < length; ++t) {
      const int s = episode.states[t];
      const std::span<const double> pi = policy.row(s);
      double* g = g_s_a.data() + static_cast<size_t>(s) * A;
      for (int a = 0; a < A; ++a) g[a] -= weights[t] * pi[a];
      g[episode.actions[t]] += weights[t];
      if (!visited[s]) {
        visited[s] = 1;
        visited_states.push_back(s);
      }
    }
    for (const int s : visited_states) {
      for (int a = 0; a < A; ++a) {
        const int64_t i = static_cast<int64_t>(s) * A + a;
        estimate->mean_s_a[i] += g_s_a[i];
        entry_index.push_back(i);
        entry_value.push_back(g_s_a[i]);
        ++entries_of_component[i];
        g_s_a[i] = 0.0;
      }
      visited[s] = 0;
    }
    visited_states.clear();
  }
  for (double& mean : estimate->mean_s_a) mean /= K;
  for (size_t n = 0; n < entry_index.size(); ++n) {
    const double deviation =
        entry_value[n] - estimate->mean_s_a[entry_index[n]];
    estimate->variance_s_a[entry_index[n]] += deviation * deviation;
  }
  for (size_t i = 0; i < estimate->variance_s_a.size(); ++i) {
    // Episodes that never visited the state have g_k = 0 there.
    const double mean = estimate->mean_s_a[i];
    estimate->variance_s_a[i] +=
        static_cast<double>(K - entries_of_component[i]) * mean * mean;
    estimate->variance_s_a[i] /= K - 1;
    estimate->total_variance += estimate->variance_s_a[i];
  }
}

}  // namespace

GradientEstimate EstimatePolicyGradient(const Mdp& mdp,
                                        const StochasticPolicy& policy,
                                        std::span<const Episode> episodes,
                                        GradientEstimator estimator,
                                        const Baseline& baseline,
                                        double gamma) {
  int longest = 1;
  for (const Episode& episode : episodes) {
    longest = std::max(longest, episode.length());
  }
  CheckValueRange(mdp, gamma, longest,
                  EstimateHeadroom(longest, static_cast<int>(episodes.size())));
  EstimateWorkspace work;
  GradientEstimate estimate;
  EstimatePolicyGradientInto(mdp, policy, episodes, estimator, baseline, gamma,
                             &work, &estimate);
  return estimate;
}

std::vector<double> LearnTdBaseline(const Mdp& mdp,
                                    std::span<const Episode> episodes,
                                    int horizon, double gamma) {
  CheckHorizonAndDiscount(horizon, gamma);
  std::vector<Transition> transitions;
  for (const Episode& episode : episodes) {
    const int length = episode.length();
    for (int t = 0; t < length; ++t) {
      Transition transition;
      transition.state = episode.states[t];
      transition.action = episode.actions[t];
      transition.reward = episode.rewards[t];
      if (t + 1 < length) {
        transition.next_state = episode.states[t + 1];
      } else if (episode.terminated) {
        // Episode does not record the terminal state entered; done makes the
        // target r alone, so any index will do.
        transition.next_state = transition.state;
        transition.done = true;
      } else {
        continue;
      }
      transitions.push_back(transition);
    }
  }
  std::vector<double> values_s(mdp.num_states(), 0.0);
  if (transitions.empty()) return values_s;
  LstdOptions lstd;
  lstd.gamma = TdBaselineDiscount(horizon, gamma);
  const TdResult td = RunLstd(
      mdp, TabulateTransitions(transitions),
      LinearValueFunction(FeatureMatrix::Identity(mdp.num_states())), lstd);
  // Tabular A is strictly diagonally dominant for a discount below 1, so
  // LSTD does not fail; were it to, b = 0 is still unbiased.
  if (td.summary.termination == Termination::kConverged) values_s = td.values;
  return values_s;
}

const char* BaselineSourceName(BaselineSource source) {
  return kBaselineSourceNames.Name(source);
}

std::vector<std::string> BaselineSourceNames() {
  return kBaselineSourceNames.Names();
}

BaselineSource ParseBaselineSource(std::string_view name) {
  return kBaselineSourceNames.Parse(name);
}

const char* AscentName(Ascent ascent) { return kAscentNames.Name(ascent); }

std::vector<std::string> AscentNames() { return kAscentNames.Names(); }

Ascent ParseAscent(std::string_view name) { return kAscentNames.Parse(name); }

bool PolicyGradientOptions::IsValid(std::string* error) const {
  if (horizon <= 0) {
    *error = internal::StrFormat("the horizon must be > 0, got %d", horizon);
    return false;
  }
  if (!(gamma > 0.0 && gamma <= 1.0)) {
    *error = "gamma must be in (0, 1], got " + internal::FormatNumber(gamma);
    return false;
  }
  if (episodes_per_step < 2) {
    *error = internal::StrFormat(
        "episodes per step must be at least 2 (for a variance), got %d",
        episodes_per_step);
    return false;
  }
  if (iterations < 0) {
    *error = internal::StrFormat("iterations must be >= 0, got %d", iterations);
    return false;
  }
  if (!(step_size > 0.0) || !std::isfinite(step_size)) {
    *error = "the step size must be a number > 0, got " +
             internal::FormatNumber(step_size);
    return false;
  }
  if (!(step_decay >= 0.0) || !std::isfinite(step_decay)) {
    *error = "the step decay must be a number >= 0, got " +
             internal::FormatNumber(step_decay);
    return false;
  }
  if (!(probability_floor > 0.0 && probability_floor <= 1.0)) {
    *error = "the probability floor must be in (0, 1], got " +
             internal::FormatNumber(probability_floor);
    return false;
  }
  if (!(step_limit >= 0.0)) {
    *error = "the step limit must be a number >= 0, got " +
             internal::FormatNumber(step_limit);
    return false;
  }
  if (progress_every <= 0) {
    *error = internal::StrFormat("progress_every must be > 0, got %d",
                                 progress_every);
    return false;
  }
  if (exact_objective_every < 0) {
    *error = internal::StrFormat("exact_objective_every must be >= 0, got %d",
                                 exact_objective_every);
    return false;
  }
  if (baseline == BaselineSource::kStateValues && state_baseline.empty()) {
    *error = "a state-values baseline needs its values";
    return false;
  }
  return true;
}

PolicyGradientResult TrainPolicyGradient(
    const Mdp& mdp, const PolicyGradientOptions& options,
    std::span<const double> initial_theta_s_a) {
  const Stopwatch stopwatch;
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  // The exact references and the episodes' steps grow with H x S.
  CheckStageValueCount(options.horizon, S);
  if (options.baseline == BaselineSource::kStateValues) {
    Baseline::StateValues(options.state_baseline).Check(S, options.horizon);
  }
  CheckValueRange(mdp, options.gamma, options.horizon,
                  EstimateHeadroom(options.horizon, options.episodes_per_step));
  if (options.estimator == GradientEstimator::kBaseline &&
      options.baseline == BaselineSource::kTd) {
    CheckValueRange(mdp, TdBaselineDiscount(options.horizon, options.gamma));
  }
  PolicyGradientResult result;
  if (initial_theta_s_a.empty()) {
    result.theta_s_a.assign(static_cast<size_t>(S) * A, 0.0);
  } else {
    result.theta_s_a.assign(initial_theta_s_a.begin(), initial_theta_s_a.end());
  }
  SoftmaxPolicyInto(result.theta_s_a, S, A, &result.policy, mdp.availability());

  const auto exact_due = [&](int iteration) {
    return options.exact_objective_every > 0 &&
           (iteration % options.exact_objective_every == 0 ||
            iteration == options.iterations);
  };
  Rng rng(options.seed);
  std::vector<Episode> episodes(options.episodes_per_step);
  std::vector<double> visits_s(S, 0.0);
  const internal::CsrView model(mdp);
  std::vector<double> values_t_s;
  std::vector<double> td_values_s;
  EstimateWorkspace work;
  GradientEstimate estimate;
  for (int n = 0; n < options.iterations; ++n) {
    LearningCurvePoint point;
    point.iteration = n;
    point.exact_objective = kNaN;
    if (exact_due(n)) {
      point.exact_objective =
          ComputeExactPolicyGradient(mdp, result.policy, options.horizon,
                                     options.gamma)
              .objective;
    }
    Baseline baseline;
    if (options.estimator == GradientEstimator::kBaseline) {
      if (options.baseline == BaselineSource::kExact) {
        PolicyValuesInto(model, result.policy, options.horizon, options.gamma,
                         &values_t_s);
        baseline = Baseline::TimeValues(values_t_s, S);
      } else if (options.baseline == BaselineSource::kStateValues) {
        baseline = Baseline::StateValues(options.state_baseline);
      } else if (options.baseline == BaselineSource::kTd && n > 0) {
        // `episodes` still holds the previous step's.
        td_values_s =
            LearnTdBaseline(mdp, episodes, options.horizon, options.gamma);
        baseline = Baseline::StateValues(td_values_s);
      }
    }
    double total_return = 0.0;
    for (Episode& episode : episodes) {
      SampleEpisodeInto(mdp, result.policy, options.horizon, rng, &episode);
      total_return += DiscountedReturn(episode, options.gamma);
    }
    point.estimated_objective = total_return / options.episodes_per_step;
    EstimatePolicyGradientInto(mdp, result.policy, episodes, options.estimator,
                               baseline, options.gamma, &work, &estimate);
    const double step = options.step_size / (1.0 + options.step_decay * n);
    if (options.ascent != Ascent::kPlain) {
      std::fill(visits_s.begin(), visits_s.end(), 0.0);
      for (const Episode& episode : episodes) {
        for (const int s : episode.states) visits_s[s] += 1.0;
      }
    }
    const double limit = options.step_limit > 0.0
                             ? options.step_limit
                             : std::numeric_limits<double>::infinity();
    // max |theta|, to see the parameters leave the range of a double (a step
    // size too large with no step limit).
    double largest = 0.0;
    for (int s = 0; s < S; ++s) {
      double scale = step;
      if (options.ascent != Ascent::kPlain) {
        if (visits_s[s] == 0.0) continue;
        scale *= options.episodes_per_step / visits_s[s];
      }
      const std::span<const double> pi = result.policy.row(s);
      double* theta = result.theta_s_a.data() + static_cast<size_t>(s) * A;
      const double* g = estimate.mean_s_a.data() + static_cast<size_t>(s) * A;
      for (int a = 0; a < A; ++a) {
        const double change =
            options.ascent == Ascent::kNatural
                ? scale * g[a] / std::max(pi[a], options.probability_floor)
                : scale * g[a];
        theta[a] += std::clamp(change, -limit, limit);
        largest = internal::MaxKeepingNaN(largest, std::abs(theta[a]));
      }
    }
    result.learning_curve.push_back(point);
    if (!std::isfinite(largest)) {
      result.summary.termination = Termination::kDiverged;
      result.summary.iterations = n + 1;
      break;
    }
    SoftmaxPolicyInto(result.theta_s_a, S, A, &result.policy,
                      mdp.availability());
    if (options.on_progress && (n + 1) % options.progress_every == 0) {
      options.on_progress(n + 1, point.estimated_objective);
    }
  }
  result.summary.algorithm = std::string("policy-gradient/") +
                             GradientEstimatorName(options.estimator);
  if (result.summary.termination == Termination::kDiverged) {
    result.exact_objective = kNaN;
    result.summary.message = DivergedMessage(
        "parameters", internal::Counted(result.summary.iterations, "step"),
        "lower the step size or limit the step");
    result.summary.seconds = stopwatch.Seconds();
    return result;
  }
  LearningCurvePoint last;
  last.iteration = options.iterations;
  last.estimated_objective = kNaN;
  last.exact_objective = kNaN;
  if (exact_due(options.iterations)) {
    last.exact_objective =
        ComputeExactPolicyGradient(mdp, result.policy, options.horizon,
                                   options.gamma)
            .objective;
  }
  result.exact_objective = last.exact_objective;
  result.learning_curve.push_back(last);

  result.summary.termination = Termination::kConverged;
  result.summary.iterations = options.iterations;
  result.summary.message = internal::StrFormat(
      "stopped after the %s asked for",
      internal::Counted(options.iterations, "iteration").c_str());
  result.summary.seconds = stopwatch.Seconds();
  return result;
}

}  // namespace bellman
