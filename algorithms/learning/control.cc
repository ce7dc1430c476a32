#include "bellman/algorithms/learning/control.h"

#include <algorithm>
#include <cmath>

#include "bellman/algorithms/planning/greedy.h"
#include "bellman/algorithms/planning/planning.h"
#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/algorithms/planning/q_values.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/name_table.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

constexpr ControlMethodInfo kControlMethods[] = {
    {ControlMethod::kQLearning, "q-learning",
     "off-policy: bootstraps on max_a' Q(s', a')"},
    {ControlMethod::kSarsa, "sarsa",
     "on-policy: bootstraps on Q(s', a') of the action taken next"},
    {ControlMethod::kExpectedSarsa, "expected-sarsa",
     "bootstraps on the epsilon-greedy mean of Q(s', .)"},
};

constexpr auto kEpsilonDecayNames = MakeNameTable<EpsilonDecay>(
    "epsilon decay", {{EpsilonDecay::kConstant, "constant"},
                      {EpsilonDecay::kLinear, "linear"},
                      {EpsilonDecay::kExponential, "exponential"}});
constexpr auto kLearningRateRuleNames = MakeNameTable<LearningRateRule>(
    "learning-rate rule", {{LearningRateRule::kConstant, "constant"},
                           {LearningRateRule::kVisits, "visits"},
                           {LearningRateRule::kSteps, "steps"}});
constexpr auto kEpisodeStartNames = MakeNameTable<EpisodeStart>(
    "episode start", {{EpisodeStart::kStartDistribution, "rho"},
                      {EpisodeStart::kExploring, "exploring"}});

constexpr int64_t kProgressEvery = int64_t{1} << 16;

// The greedy actions of one row of Q among the state's available `actions`:
// the largest value and how many share it (exactly: learned values tie only
// where nothing told them apart).
struct RowMaximum {
  double value;
  int count;
};
RowMaximum Maximum(std::span<const double> q, std::span<const int> actions) {
  RowMaximum best{q[actions[0]], 1};
  for (size_t i = 1; i < actions.size(); ++i) {
    const double value = q[actions[i]];
    if (value > best.value) {
      best = {value, 1};
    } else if (value == best.value) {
      ++best.count;
    }
  }
  return best;
}

// a ~ epsilon-greedy(q) over the available `actions`, greedy ties uniformly.
int EpsilonGreedy(std::span<const double> q, std::span<const int> actions,
                  double epsilon, Rng& rng) {
  if (UniformDouble(rng) < epsilon) {
    return actions[UniformIndex(rng, actions.size())];
  }
  const RowMaximum best = Maximum(q, actions);
  int pick = static_cast<int>(UniformIndex(rng, best.count));
  for (const int a : actions) {
    if (q[a] == best.value && pick-- == 0) return a;
  }
  return actions.back();
}

// sum_a pi_eps(a|s) Q(s, a) over the available `actions`.
double EpsilonGreedyMean(std::span<const double> q,
                         std::span<const int> actions, double epsilon) {
  const RowMaximum best = Maximum(q, actions);
  double sum = 0.0;
  for (const int a : actions) sum += q[a];
  return epsilon * sum / static_cast<double>(actions.size()) +
         (1.0 - epsilon) * best.value;
}

DeterministicPolicy GreedyPolicy(const Mdp& mdp, const ActionSets& actions,
                                 std::span<const double> q) {
  const int A = mdp.num_actions();
  DeterministicPolicy policy(mdp.num_states(), 0);
  for (int s = 0; s < mdp.num_states(); ++s) {
    const std::span<const int> available = actions.of(s);
    policy[s] = available[0];
    for (const int a : available) {
      if (q[s * A + a] > q[s * A + policy[s]]) policy[s] = a;
    }
  }
  return policy;
}

double StartValue(const Mdp& mdp, const DeterministicPolicy& policy,
                  double gamma) {
  const EvaluationResult exact = EvaluatePolicyExact(mdp, policy, gamma);
  double value = 0.0;
  for (int s = 0; s < mdp.num_states(); ++s) {
    value += mdp.start_distribution()[s] * exact.values[s];
  }
  return value;
}

double MaxError(const Mdp& mdp, std::span<const double> q,
                std::span<const double> reference) {
  if (reference.empty()) return std::numeric_limits<double>::quiet_NaN();
  const int A = mdp.num_actions();
  double error = 0.0;
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_terminal(s)) continue;
    for (int a = 0; a < A; ++a) {
      if (!mdp.is_available(s, a)) continue;
      error = std::max(error, std::abs(q[s * A + a] - reference[s * A + a]));
    }
  }
  return error;
}

bool PositiveFinite(double x) { return std::isfinite(x) && x > 0.0; }

// An unavailable pair has no Q-value: NaN, as QValues has it (null in JSON).
void MarkUnavailable(const Mdp& mdp, std::vector<double>& q_s_a) {
  if (!mdp.has_unavailable_actions()) return;
  const int A = mdp.num_actions();
  for (int s = 0; s < mdp.num_states(); ++s) {
    for (int a = 0; a < A; ++a) {
      if (!mdp.is_available(s, a)) {
        q_s_a[static_cast<size_t>(s) * A + a] =
            std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
}

}  // namespace

std::span<const ControlMethodInfo> ControlMethods() { return kControlMethods; }

std::vector<std::string> ControlMethodNames() {
  std::vector<std::string> names;
  for (const ControlMethodInfo& info : kControlMethods) {
    names.push_back(info.name);
  }
  return names;
}

const char* ControlMethodName(ControlMethod method) {
  for (const ControlMethodInfo& info : kControlMethods) {
    if (info.method == method) return info.name;
  }
  return "unknown";
}

ControlMethod ParseControlMethod(std::string_view name) {
  for (const ControlMethodInfo& info : kControlMethods) {
    if (name == info.name) return info.method;
  }
  throw InvalidInput(
      UnknownNameMessage("control method", name, ControlMethodNames()));
}

const char* EpsilonDecayName(EpsilonDecay decay) {
  return kEpsilonDecayNames.Name(decay);
}
std::vector<std::string> EpsilonDecayNames() {
  return kEpsilonDecayNames.Names();
}
EpsilonDecay ParseEpsilonDecay(std::string_view name) {
  return kEpsilonDecayNames.Parse(name);
}
const char* LearningRateRuleName(LearningRateRule rule) {
  return kLearningRateRuleNames.Name(rule);
}
std::vector<std::string> LearningRateRuleNames() {
  return kLearningRateRuleNames.Names();
}
LearningRateRule ParseLearningRateRule(std::string_view name) {
  return kLearningRateRuleNames.Parse(name);
}
const char* EpisodeStartName(EpisodeStart start) {
  return kEpisodeStartNames.Name(start);
}
std::vector<std::string> EpisodeStartNames() {
  return kEpisodeStartNames.Names();
}
EpisodeStart ParseEpisodeStart(std::string_view name) {
  return kEpisodeStartNames.Parse(name);
}

double EpsilonSchedule::At(int64_t step) const {
  if (custom) return custom(step);
  const double t = static_cast<double>(step);
  switch (decay) {
    case EpsilonDecay::kConstant:
      return start;
    case EpsilonDecay::kLinear:
      return start + (end - start) * std::min(1.0, t / steps);
    case EpsilonDecay::kExponential:
      return end + (start - end) * std::exp(-t / steps);
  }
  return start;
}

bool EpsilonSchedule::IsValid(std::string* error) const {
  if (custom) return true;
  if (!(start >= 0.0 && start <= 1.0) || !(end >= 0.0 && end <= 1.0)) {
    *error = "epsilon must be in [0, 1], got start " +
             internal::FormatNumber(start) + " and end " +
             internal::FormatNumber(end);
    return false;
  }
  if (decay != EpsilonDecay::kConstant && !PositiveFinite(steps)) {
    *error = "the epsilon decay's steps must be a number > 0, got " +
             internal::FormatNumber(steps);
    return false;
  }
  return true;
}

double LearningRateSchedule::At(int64_t step, int64_t visits) const {
  if (custom) return custom(step, visits);
  switch (rule) {
    case LearningRateRule::kConstant:
      return scale;
    case LearningRateRule::kVisits:
      return scale / std::pow(static_cast<double>(visits) + offset, power);
    case LearningRateRule::kSteps:
      return scale / std::pow(static_cast<double>(step) + offset, power);
  }
  return scale;
}

bool LearningRateSchedule::IsValid(std::string* error) const {
  if (custom) return true;
  if (!PositiveFinite(scale)) {
    *error = "the learning rate must be a number > 0, got " +
             internal::FormatNumber(scale);
    return false;
  }
  if (!(power >= 0.0 && std::isfinite(power)) ||
      !(offset >= 0.0 && std::isfinite(offset))) {
    *error = "the learning rate's power and offset must be numbers >= 0, got " +
             internal::FormatNumber(power) + " and " +
             internal::FormatNumber(offset);
    return false;
  }
  if (rule == LearningRateRule::kSteps && offset == 0.0 && power > 0.0) {
    *error =
        "a learning rate by steps needs an offset > 0 (step 0 would divide "
        "by 0)";
    return false;
  }
  return true;
}

bool ControlOptions::IsValid(std::string* error) const {
  if (!(gamma >= 0.0 && gamma < 1.0)) {
    *error = "gamma must be in [0, 1) for model-free control, got " +
             internal::FormatNumber(gamma);
    return false;
  }
  if (steps < 1 || max_episode_steps < 1 || curve_points < 0) {
    *error = internal::StrFormat(
        "steps (%lld) and steps per episode (%d) must be >= 1, curve points "
        "(%d) >= 0",
        static_cast<long long>(steps), max_episode_steps, curve_points);
    return false;
  }
  if (!std::isfinite(initial_q)) {
    *error = "the initial Q must be finite";
    return false;
  }
  return epsilon.IsValid(error) && learning_rate.IsValid(error);
}

ControlResult LearnControl(const Mdp& mdp, const ControlOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  const Stopwatch stopwatch;
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  if (!options.reference_q_s_a.empty() &&
      options.reference_q_s_a.size() != static_cast<size_t>(S) * A) {
    throw InvalidInput(internal::StrFormat(
        "the reference Q has %zu values for %d states x %d actions",
        options.reference_q_s_a.size(), S, A));
  }
  std::vector<int> non_terminal;
  double start_mass = 0.0;
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) continue;
    non_terminal.push_back(s);
    start_mass += mdp.start_distribution()[s];
  }
  if (non_terminal.empty() ||
      (options.start == EpisodeStart::kStartDistribution &&
       start_mass == 0.0)) {
    throw InvalidInput(
        "no episode can start: every state the start distribution reaches "
        "is terminal");
  }

  ControlResult result;
  result.q_s_a.assign(static_cast<size_t>(S) * A, 0.0);
  result.visits_s_a.assign(static_cast<size_t>(S) * A, 0);
  for (const int s : non_terminal) {
    std::fill_n(result.q_s_a.begin() + static_cast<size_t>(s) * A, A,
                options.initial_q);
  }
  std::vector<double>& q = result.q_s_a;
  const auto row = [&](int s) {
    return std::span<const double>(q.data() + static_cast<size_t>(s) * A, A);
  };
  const ActionSets actions(mdp);
  Rng rng(options.seed);
  const auto start_state = [&] {
    if (options.start == EpisodeStart::kExploring) {
      return non_terminal[UniformIndex(rng, non_terminal.size())];
    }
    // rho conditioned on not being terminal: an episode that starts in a
    // terminal state has no step to learn from.
    while (true) {
      const int s = mdp.SampleStartState(rng);
      if (!mdp.is_terminal(s)) return s;
    }
  };
  const auto record = [&](int64_t step) {
    const DeterministicPolicy greedy = GreedyPolicy(mdp, actions, q);
    result.curve.push_back({step, options.epsilon.At(step),
                            StartValue(mdp, greedy, options.gamma),
                            MaxError(mdp, q, options.reference_q_s_a)});
  };

  const int64_t every =
      options.curve_points > 0
          ? std::max<int64_t>(1, options.steps / options.curve_points)
          : 0;
  if (every > 0) record(0);
  int s = start_state();
  ++result.episodes;
  int episode_step = 0;
  double epsilon = options.epsilon.At(0);
  int a = EpsilonGreedy(row(s), actions.of(s), epsilon, rng);
  bool finite = true;
  for (int64_t t = 0; t < options.steps; ++t) {
    const Outcome outcome = mdp.Step(s, a, rng);
    const int next = outcome.next_state;
    const double next_epsilon = options.epsilon.At(t + 1);
    const bool ends =
        outcome.done || ++episode_step >= options.max_episode_steps;
    int next_action = 0;
    // Sarsa's a' is drawn before the update, as the method is defined; the
    // others draw theirs after it, from the updated Q.
    if (options.method == ControlMethod::kSarsa && !outcome.done) {
      next_action =
          EpsilonGreedy(row(next), actions.of(next), next_epsilon, rng);
    }
    double target = outcome.reward;
    if (!outcome.done) {
      switch (options.method) {
        case ControlMethod::kQLearning:
          target += options.gamma * Maximum(row(next), actions.of(next)).value;
          break;
        case ControlMethod::kSarsa:
          target +=
              options.gamma * q[static_cast<size_t>(next) * A + next_action];
          break;
        case ControlMethod::kExpectedSarsa:
          target +=
              options.gamma *
              EpsilonGreedyMean(row(next), actions.of(next), next_epsilon);
          break;
      }
    }
    const size_t pair = static_cast<size_t>(s) * A + a;
    const int64_t visits = ++result.visits_s_a[pair];
    q[pair] += options.learning_rate.At(t, visits) * (target - q[pair]);
    epsilon = next_epsilon;
    if (ends) {
      s = start_state();
      ++result.episodes;
      episode_step = 0;
      a = EpsilonGreedy(row(s), actions.of(s), epsilon, rng);
    } else {
      s = next;
      a = options.method == ControlMethod::kSarsa
              ? next_action
              : EpsilonGreedy(row(s), actions.of(s), epsilon, rng);
    }
    if ((t + 1) % kProgressEvery == 0) {
      finite = std::all_of(q.begin(), q.end(),
                           [](double x) { return std::isfinite(x); });
      if (!finite) break;
      if (options.on_progress) options.on_progress(t + 1);
    }
    if (every > 0 && ((t + 1) % every == 0 || t + 1 == options.steps)) {
      record(t + 1);
    }
  }
  finite = finite && std::all_of(q.begin(), q.end(),
                                 [](double x) { return std::isfinite(x); });
  Summary& summary = result.summary;
  summary.algorithm = ControlMethodName(options.method);
  summary.iterations = static_cast<int>(
      std::min<int64_t>(options.steps, std::numeric_limits<int>::max()));
  if (!finite) {
    summary.termination = Termination::kDiverged;
    summary.message =
        DivergedMessage("Q-values", "some steps", "lower the learning rate");
    summary.seconds = stopwatch.Seconds();
    return result;
  }
  result.greedy_policy = GreedyPolicy(mdp, actions, q);
  MarkUnavailable(mdp, q);
  result.greedy_value = StartValue(mdp, result.greedy_policy, options.gamma);
  summary.termination = Termination::kConverged;
  summary.message = internal::StrFormat(
      "ran %s (%s)", internal::Counted(options.steps, "step").c_str(),
      internal::Counted(result.episodes, "episode").c_str());
  summary.seconds = stopwatch.Seconds();
  return result;
}

std::vector<double> OptimalQValues(const Mdp& mdp, double gamma) {
  PlanningOptions exact;
  exact.algorithm = PlanningAlgorithm::kPolicyIteration;
  exact.gamma = gamma;
  return QValues(mdp, Plan(mdp, exact).values, gamma);
}

}  // namespace bellman
