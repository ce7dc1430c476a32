#ifndef BELLMAN_ALGORITHMS_LEARNING_CONTROL_H_
#define BELLMAN_ALGORITHMS_LEARNING_CONTROL_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/algorithms/planning/summary.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// Tabular model-free control (Sutton & Barto, ch. 6): Q(s, a) learned from
// sampled transitions alone, acting epsilon-greedily in Q. After each step
// (s, a, r, s'),
//
//   Q(s, a) += alpha (target - Q(s, a)),
//
// with target r when s' is terminal, and otherwise
//   q-learning       r + gamma max_a' Q(s', a')             (off-policy)
//   sarsa            r + gamma Q(s', a'), a' the action then taken in s'
//   expected-sarsa   r + gamma sum_a' pi_eps(a'|s') Q(s', a')
// pi_eps being the epsilon-greedy policy of Q at that step. The behaviour
// takes a uniformly random action with probability epsilon, else a greedy one
// (ties among the greedy actions broken uniformly at random, so that an
// untouched Q does not always try action 0; pi_eps shares the greedy mass
// among them alike). Terminal states keep Q = 0.
//
// Episodes start at s_0 ~ rho, or with exploring starts at a state drawn
// uniformly among the non-terminal ones, and end on entering a terminal
// state or after max_episode_steps steps; a cut-off episode still
// bootstraps from its last state, since the cut is not the model's.
//
// With every pair visited infinitely often, sum alpha = infinity and sum
// alpha^2 < infinity per pair (1 / n(s,a)^omega, omega in (1/2, 1]), and
// epsilon -> 0 for sarsa, Q -> Q* (Watkins & Dayan 1992; Singh et al. 2000).
// The tests (control_test.cc) say what a finite budget gives.

enum class ControlMethod { kQLearning, kSarsa, kExpectedSarsa };

// One method: what a command line, a test or a table needs to offer it.
struct ControlMethodInfo {
  ControlMethod method;
  const char* name;         // the --method value
  const char* description;  // for --help
};
// Every control method, the only list of them.
std::span<const ControlMethodInfo> ControlMethods();
std::vector<std::string> ControlMethodNames();
const char* ControlMethodName(ControlMethod method);
// Throws InvalidInput naming the valid methods.
ControlMethod ParseControlMethod(std::string_view name);

// epsilon_t at step t (0-based, counted over the whole run):
//   constant      start
//   linear        start + (end - start) min(1, t / steps)
//   exponential   end + (start - end) exp(-t / steps)
// `custom`, when set, replaces them: pymdptoolbox's QLearning explores with
// 1 / log(t + 2), for one.
enum class EpsilonDecay { kConstant, kLinear, kExponential };
const char* EpsilonDecayName(EpsilonDecay decay);
std::vector<std::string> EpsilonDecayNames();
EpsilonDecay ParseEpsilonDecay(std::string_view name);

struct EpsilonSchedule {
  EpsilonDecay decay = EpsilonDecay::kExponential;
  double start = 1.0;       // in [0, 1]
  double end = 0.05;        // in [0, 1]
  double steps = 100000.0;  // > 0: the ramp's length, or the time constant
  std::function<double(int64_t step)> custom;

  double At(int64_t step) const;
  bool IsValid(std::string* error) const;
};

// alpha for the update of (s, a) at step t:
//   constant   scale
//   visits     scale / (n + offset)^power, n = visits of (s, a), this one
//              included (1 on the first)
//   steps      scale / (t + offset)^power, t the 0-based step of the run
// pymdptoolbox's QLearning is steps with scale 1, offset 2, power 0.5.
// `custom`, when set, replaces them.
enum class LearningRateRule { kConstant, kVisits, kSteps };
const char* LearningRateRuleName(LearningRateRule rule);
std::vector<std::string> LearningRateRuleNames();
LearningRateRule ParseLearningRateRule(std::string_view name);

struct LearningRateSchedule {
  LearningRateRule rule = LearningRateRule::kVisits;
  double scale = 1.0;   // > 0
  double power = 0.8;   // >= 0
  double offset = 0.0;  // >= 0; with steps, (0 + offset) must be > 0
  std::function<double(int64_t step, int64_t visits)> custom;

  double At(int64_t step, int64_t visits) const;
  bool IsValid(std::string* error) const;
};

enum class EpisodeStart { kStartDistribution, kExploring };
const char* EpisodeStartName(EpisodeStart start);
std::vector<std::string> EpisodeStartNames();
EpisodeStart ParseEpisodeStart(std::string_view name);

struct ControlOptions {
  ControlMethod method = ControlMethod::kQLearning;
  double gamma = 0.9;       // in [0, 1)
  int64_t steps = 1000000;  // transitions sampled in all, >= 1
  int max_episode_steps = 100;
  EpisodeStart start = EpisodeStart::kStartDistribution;
  EpsilonSchedule epsilon;
  LearningRateSchedule learning_rate;
  double initial_q = 0.0;  // every non-terminal Q(s, a) at the start
  uint64_t seed = 1;
  // The learning curve: this many points evenly spaced over the run (and the
  // last step), each the greedy policy's exact value (one sparse LU); 0:
  // none.
  int curve_points = 50;
  // Q* by state then action (S x A), for the curve's error; may be empty.
  std::vector<double> reference_q_s_a;
  // Called every 2^16 steps with the steps done.
  std::function<void(int64_t steps)> on_progress;

  bool IsValid(std::string* error) const;
};

struct ControlCurvePoint {
  int64_t step = 0;
  double epsilon = std::numeric_limits<double>::quiet_NaN();
  // rho . V^pi of the greedy policy of Q at that step, exactly.
  double greedy_value = std::numeric_limits<double>::quiet_NaN();
  // max |Q - Q*| over available non-terminal (s, a); NaN without
  // reference_q_s_a.
  double q_error = std::numeric_limits<double>::quiet_NaN();
};

struct ControlResult {
  // S x A, state-major; 0 on terminals, NaN on pairs whose action is not
  // available (Mdp, "Action sets"): every draw, maximum and mean of the
  // methods ranges over a state's available actions only.
  std::vector<double> q_s_a;
  std::vector<int64_t> visits_s_a;    // updates of each pair
  DeterministicPolicy greedy_policy;  // ties to the lowest action
  double greedy_value = std::numeric_limits<double>::quiet_NaN();
  std::vector<ControlCurvePoint> curve;
  int64_t episodes = 0;  // started
  // algorithm the method's name; kConverged when the budget of steps ran
  // (the method's only stopping rule), kDiverged when Q stopped being
  // finite; iterations the steps.
  Summary summary;
};

// Throws InvalidInput for invalid options, a reference of the wrong size, or
// a model whose start distribution (or, with exploring starts, whose states)
// has no non-terminal state to start from.
ControlResult LearnControl(const Mdp& mdp, const ControlOptions& options);

// Q*(s, a) = r(s, a) + gamma sum_s' P(s'|s,a) V*(s'), S x A state-major, with
// V* by policy iteration (exact evaluation): the reference of the tests and
// the tools. NaN for an unavailable pair, as QValues gives it.
std::vector<double> OptimalQValues(const Mdp& mdp, double gamma);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_LEARNING_CONTROL_H_
