// The kernels of bellman.mdptoolbox: pymdptoolbox's algorithms one step at a
// time (a Bellman backup, a Gauss-Seidel pass, a policy evaluation), so that
// the Python classes keep pymdptoolbox's stopping rules and iteration counts
// while the work per state runs here, on Bellman's sweeps.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bellman/algorithms/planning/backup.h"
#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/algorithms/planning/sweeps.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp.h"
#include "bellman/python/bindings/bindings.h"

namespace bellman::python {
namespace {

using Reals = py::array_t<double, py::array::c_style | py::array::forcecast>;
// Arrays the kernels write into: the caller's own memory, never a converted
// copy (the arguments taking them are noconvert).
using Values = py::array_t<double, py::array::c_style>;
using Actions = py::array_t<int32_t, py::array::c_style>;

// The largest and smallest entry of next - v: pymdptoolbox's stopping
// quantities are the span (largest minus smallest) and, for relative value
// iteration, the smallest.
struct ChangeRange {
  double largest = -INFINITY;
  double smallest = INFINITY;
};

void Include(ChangeRange& range, double change) {
  range.largest = internal::MaxKeepingNaN(range.largest, change);
  range.smallest = -internal::MaxKeepingNaN(-range.smallest, -change);
}

// One model with pymdptoolbox's r(s,a). The toolbox computes r(s,a) itself
// from its reward conventions ((S,), (S, A), (A, S, S), sparse); the kernels
// use exactly those numbers rather than the model's sum of P times the
// per-transition rewards, which differs by rounding and would break ties that
// are exact in pymdptoolbox (its policy is the first maximal action).
class Kernel {
 public:
  Kernel(std::shared_ptr<const Mdp> mdp, Reals rewards_a_s, int threads)
      : mdp_(std::move(mdp)),
        rewards_a_s_(rewards_a_s.data(),
                     rewards_a_s.data() + rewards_a_s.size()),
        view_(*mdp_),
        threads_(threads) {
    const int64_t rows =
        static_cast<int64_t>(mdp_->num_states()) * mdp_->num_actions();
    if (rewards_a_s.ndim() != 1 || rewards_a_s.shape(0) != rows) {
      throw InvalidInput(
          internal::StrFormat("rewards: need A * S = %lld values, action-major",
                              static_cast<long long>(rows)));
    }
    view_.expected_rewards = rewards_a_s_.data();
  }

  // next = T v - shift with the first maximal action in policy (numpy's
  // argmax); returns the range of next - v.
  ChangeRange Greedy(const Reals& v, double gamma, double shift, Values& next,
                     Actions& policy) const {
    CheckStates(v, "v");
    CheckStates(next, "next");
    CheckStates(policy, "policy");
    double* out = next.mutable_data();
    int32_t* actions = policy.mutable_data();
    const double* in = v.data();
    if (in == out) throw InvalidInput("greedy: v and next must not overlap");
    py::gil_scoped_release released;
    // A zero tie tolerance and no kept action: an action replaces the best so
    // far only when strictly larger.
    std::fill(actions, actions + view_.num_states, 0);
    internal::GreedySweep(view_, in, gamma, 0.0, false, threads_, actions, out);
    ChangeRange range;
    for (int s = 0; s < view_.num_states; ++s) {
      out[s] -= shift;
      Include(range, out[s] - in[s]);
    }
    return range;
  }

  // One Gauss-Seidel pass in the natural state order, v updated in place (as
  // pymdptoolbox's loop over s); with a policy, it receives each state's
  // first maximal action. Returns the range of new - old.
  ChangeRange GaussSeidel(double gamma, Values& v,
                          std::optional<Actions> policy) const {
    CheckStates(v, "v");
    if (policy) CheckStates(*policy, "policy");
    double* values = v.mutable_data();
    int32_t* actions = policy ? policy->mutable_data() : nullptr;
    py::gil_scoped_release released;
    ChangeRange range;
    for (int s = 0; s < view_.num_states; ++s) {
      double best = view_.ActionValue(s, values, gamma);  // row of (s, 0)
      int chosen = 0;
      for (int a = 1; a < view_.num_actions; ++a) {
        const double q = view_.ActionValue(view_.row(s, a), values, gamma);
        if (q > best) {
          best = q;
          chosen = a;
        }
      }
      Include(range, best - values[s]);
      values[s] = best;
      if (actions != nullptr) actions[s] = chosen;
    }
    return range;
  }

  // Iterative policy evaluation from v: v = r_pi + gamma P_pi v until the
  // sup-norm change is below `threshold` or `max_iterations` sweeps have
  // run. Returns the values and each sweep's change.
  std::pair<py::array_t<double>, std::vector<double>> EvaluateIteratively(
      const Actions& policy, const Reals& v, double gamma, double threshold,
      int max_iterations) const {
    CheckStates(policy, "policy");
    CheckStates(v, "v");
    const int32_t* actions = CheckedActions(policy);
    std::vector<double> current(v.data(), v.data() + view_.num_states);
    std::vector<double> next(view_.num_states);
    std::vector<double> changes;
    {
      py::gil_scoped_release released;
      for (int sweep = 1;; ++sweep) {
        const double change = internal::PolicySweep(
            view_, actions, current.data(), gamma, threads_, next.data());
        current.swap(next);
        changes.push_back(change);
        if (change < threshold || sweep >= max_iterations) break;
        // Between sweeps: a pending Ctrl-C ends the evaluation.
        py::gil_scoped_acquire acquired;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      }
    }
    py::array_t<double> values(view_.num_states);
    std::copy(current.begin(), current.end(), values.mutable_data());
    return {values, changes};
  }

  // V^pi by one sparse LU solve of (I - gamma P_pi) V = r_pi, with the
  // model's r(s,a) (P times the rewards it was built with: the toolbox's up
  // to rounding, which a linear solve's own rounding exceeds anyway).
  py::array_t<double> EvaluateExactly(const Actions& policy,
                                      double gamma) const {
    CheckStates(policy, "policy");
    const int32_t* actions = CheckedActions(policy);
    DeterministicPolicy chosen(actions, actions + view_.num_states);
    EvaluationResult result;
    {
      py::gil_scoped_release released;
      result = EvaluatePolicyExact(*mdp_, chosen, gamma);
    }
    py::array_t<double> values(view_.num_states);
    std::copy(result.values.begin(), result.values.end(),
              values.mutable_data());
    return values;
  }

  // min over (s, a) of P(s'|s,a) for each s': the columns' minima of all the
  // transition matrices, an unstored entry counting as 0 (Puterman's
  // ergodicity coefficient for the bound on value iteration's iterations).
  py::array_t<double> ColumnMinima() const {
    const int num_states = view_.num_states;
    const int64_t rows = static_cast<int64_t>(num_states) * view_.num_actions;
    std::vector<int64_t> stored(num_states, 0);
    py::array_t<double> minima(num_states);
    double* smallest = minima.mutable_data();
    std::fill(smallest, smallest + num_states, INFINITY);
    for (int64_t k = 0; k < view_.offsets[rows]; ++k) {
      const int column = view_.next_states[k];
      ++stored[column];
      smallest[column] = std::min(smallest[column], view_.probabilities[k]);
    }
    // Each row stores a column at most once, so a column is full when every
    // row stores it.
    for (int s = 0; s < num_states; ++s) {
      if (stored[s] < rows) smallest[s] = 0.0;
    }
    return minima;
  }

  int num_states() const { return view_.num_states; }
  int num_actions() const { return view_.num_actions; }

 private:
  void CheckStates(const py::array& array, const char* name) const {
    if (array.ndim() != 1 || array.shape(0) != view_.num_states) {
      throw InvalidInput(internal::StrFormat("%s: need S = %d values", name,
                                             view_.num_states));
    }
  }

  const int32_t* CheckedActions(const Actions& policy) const {
    const int32_t* actions = policy.data();
    for (int s = 0; s < view_.num_states; ++s) {
      if (actions[s] < 0 || actions[s] >= view_.num_actions) {
        throw InvalidInput(internal::StrFormat(
            "policy: state %d takes action %d, not in [0, %d)", s, actions[s],
            view_.num_actions));
      }
    }
    return actions;
  }

  std::shared_ptr<const Mdp> mdp_;
  std::vector<double> rewards_a_s_;
  internal::CsrView view_;
  int threads_;
};

// numpy's legacy generator (numpy.random's global RandomState), continued
// from its state: MT19937 with numpy's conversions, so that a run here draws
// what pymdptoolbox's calls to numpy.random draw, one for one.
class NumpyLegacyRandom {
 public:
  static constexpr int kKeys = 624;

  NumpyLegacyRandom(uint32_t* key, int position)
      : key_(key), position_(position) {}

  int position() const { return position_; }

  uint32_t Next32() {
    if (position_ >= kKeys) Regenerate();
    uint32_t y = key_[position_++];
    y ^= y >> 11;
    y ^= (y << 7) & 0x9d2c5680u;
    y ^= (y << 15) & 0xefc60000u;
    y ^= y >> 18;
    return y;
  }

  // numpy.random.random(): 53 bits from two draws.
  double NextDouble() {
    const int32_t high = static_cast<int32_t>(Next32() >> 5);
    const int32_t low = static_cast<int32_t>(Next32() >> 6);
    return (high * 67108864.0 + low) / 9007199254740992.0;
  }

  // numpy.random.randint(0, n), n >= 1: the legacy masked rejection (no
  // draw at all when n = 1).
  int Below(int n) {
    const uint32_t largest = static_cast<uint32_t>(n - 1);
    if (largest == 0) return 0;
    uint32_t mask = largest;
    for (int shift = 1; shift < 32; shift *= 2) mask |= mask >> shift;
    uint32_t value;
    do {
      value = Next32() & mask;
    } while (value > largest);
    return static_cast<int>(value);
  }

 private:
  void Regenerate() {
    constexpr int kShift = 397;
    constexpr uint32_t kMatrix = 0x9908b0dfu;
    const auto twist = [&](int i, int next, int far) {
      const uint32_t y = (key_[i] & 0x80000000u) | (key_[next] & 0x7fffffffu);
      key_[i] = key_[far] ^ (y >> 1) ^ ((y & 1u) != 0 ? kMatrix : 0u);
    };
    for (int i = 0; i < kKeys; ++i) {
      twist(i, (i + 1) % kKeys, (i + kShift) % kKeys);
    }
    position_ = 0;
  }

  uint32_t* key_;
  int position_;
};

// pymdptoolbox's Q-learning, step for step: a random start, then n_iter
// steps, a new random start every 100; the greedy action (the first maximal
// Q) with probability 1 - 1/log(n + 2), else a random one; the next state
// by walking the row's running sum up to a uniform draw (the last state when
// it never reaches it); Q(s,a) += (r + gamma max Q(s', .) - Q(s,a)) /
// sqrt(n + 2). Q (S x A, row-major) is updated in place, and so is numpy's
// state (`key`, 624 words, and the returned position). Returns |dQ| of each
// step.
std::pair<py::array_t<double>, int> QLearning(
    const Mdp& mdp, double gamma, int num_steps, Values& q_s_a,
    py::array_t<uint32_t, py::array::c_style>& key, int position) {
  const int num_states = mdp.num_states();
  const int num_actions = mdp.num_actions();
  if (q_s_a.ndim() != 2 || q_s_a.shape(0) != num_states ||
      q_s_a.shape(1) != num_actions) {
    throw InvalidInput(internal::StrFormat("Q: need shape (S, A) = (%d, %d)",
                                           num_states, num_actions));
  }
  if (key.ndim() != 1 || key.shape(0) != NumpyLegacyRandom::kKeys ||
      position < 0 || position > NumpyLegacyRandom::kKeys) {
    throw InvalidInput(
        "numpy's random state: need 624 keys and a position "
        "in [0, 624]");
  }
  if (num_steps < 0) throw InvalidInput("Q-learning: negative step count");
  if (num_states == 0 || num_actions == 0) {
    throw InvalidInput("Q-learning: the model has no states or no actions");
  }
  py::array_t<double> changes(num_steps);
  double* change = changes.mutable_data();
  double* q = q_s_a.mutable_data();
  NumpyLegacyRandom random(key.mutable_data(), position);
  const internal::CsrView view(mdp);
  const EntryRewards rewards = mdp.rewards();
  const auto best_action = [&](int s) {
    int best = 0;
    for (int a = 1; a < num_actions; ++a) {
      if (q[s * num_actions + a] > q[s * num_actions + best]) best = a;
    }
    return best;
  };
  {
    py::gil_scoped_release released;
    int s = random.Below(num_states);
    for (int n = 1; n <= num_steps; ++n) {
      if (n % 100 == 0) s = random.Below(num_states);
      const int a = random.NextDouble() < 1.0 - 1.0 / std::log(n + 2.0)
                        ? best_action(s)
                        : random.Below(num_actions);
      const double u = random.NextDouble();
      int next = num_states - 1;
      // A draw that reaches no column (u = 0, or a row summing to just below
      // u) ends in the last state, possibly outside the row's transitions;
      // its reward is then r(s,a).
      const int64_t row = view.row(s, a);
      double reward = view.expected_rewards[row];
      double reached = 0.0;
      for (int32_t k = view.offsets[row]; u > 0.0 && k < view.offsets[row + 1];
           ++k) {
        reached += view.probabilities[k];
        if (!(reached < u)) {
          next = view.next_states[k];
          reward = rewards[k];
          break;
        }
      }
      const double delta = reward +
                           gamma * q[next * num_actions + best_action(next)] -
                           q[s * num_actions + a];
      const double step = (1.0 / std::sqrt(n + 2.0)) * delta;
      q[s * num_actions + a] = q[s * num_actions + a] + step;
      change[n - 1] = std::abs(step);
      s = next;
      // Every 2^16 steps, a pending Ctrl-C ends the run (Q keeps the steps
      // made; numpy's state is left as it was).
      if ((n & 0xffff) == 0) {
        py::gil_scoped_acquire acquired;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      }
    }
  }
  return {changes, random.position()};
}

py::tuple RangeTuple(const ChangeRange& range) {
  return py::make_tuple(range.largest, range.smallest);
}

}  // namespace

void BindToolbox(py::module_& module) {
  py::class_<Kernel>(module, "_ToolboxKernel")
      .def(py::init<std::shared_ptr<const Mdp>, Reals, int>(), py::arg("mdp"),
           py::arg("rewards_a_s"), py::arg("threads"))
      .def_property_readonly("num_states", &Kernel::num_states)
      .def_property_readonly("num_actions", &Kernel::num_actions)
      .def(
          "greedy",
          [](const Kernel& kernel, const Reals& v, double gamma, double shift,
             Values& next, Actions& policy) {
            return RangeTuple(kernel.Greedy(v, gamma, shift, next, policy));
          },
          py::arg("v"), py::arg("gamma"), py::arg("shift"),
          py::arg("next").noconvert(), py::arg("policy").noconvert())
      .def(
          "gauss_seidel",
          [](const Kernel& kernel, double gamma, Values& v,
             std::optional<Actions> policy) {
            return RangeTuple(kernel.GaussSeidel(gamma, v, std::move(policy)));
          },
          py::arg("gamma"), py::arg("v").noconvert(),
          py::arg("policy").noconvert() = py::none())
      .def("evaluate_iteratively", &Kernel::EvaluateIteratively,
           py::arg("policy").noconvert(), py::arg("v"), py::arg("gamma"),
           py::arg("threshold"), py::arg("max_iterations"))
      .def("evaluate_exactly", &Kernel::EvaluateExactly,
           py::arg("policy").noconvert(), py::arg("gamma"))
      .def("column_minima", &Kernel::ColumnMinima);
  module.def("_toolbox_q_learning", &QLearning, py::arg("mdp"),
             py::arg("gamma"), py::arg("num_steps"),
             py::arg("q_s_a").noconvert(), py::arg("key").noconvert(),
             py::arg("position"));
}

}  // namespace bellman::python
