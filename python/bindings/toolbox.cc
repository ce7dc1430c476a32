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

  // V^pi by one sparse LU solve of (I - gamma P_pi) V = r_pi.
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
}

}  // namespace bellman::python
