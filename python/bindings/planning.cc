// Planning from Python: every planner of the registry, its options checked as
// the command line checks them, the GIL released while it runs and Ctrl-C
// heard between its iterations.
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bellman/algorithms/planners.h"
#include "bellman/algorithms/planning/q_values.h"
#include "bellman/backends/lp_registry.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/policy.h"
#include "bellman/python/bindings/bindings.h"

namespace bellman::python {
namespace {

using Reals = py::array_t<double, py::array::c_style | py::array::forcecast>;

// What solve() returns: the planner's result, which owns the arrays that
// Python sees as views, with the LP's outcome where a backend ran.
struct Solution : PlanningResult {
  std::string lp_backend;
  std::optional<LpResult> lp;
  // With q_values=True: Q(s, a) of the returned values, state-major, and
  // each state's action gap; else empty.
  std::vector<double> q_s_a;
  std::vector<double> action_gaps;
  int num_actions = 0;
};

// What q_values() returns: Q of given values and the action gaps.
struct QValueTable {
  std::vector<double> q_s_a;
  std::vector<double> action_gaps;
  int num_actions = 0;
};

// The options a planner does not read are refused, as `bellman solve` refuses
// them, rather than silently ignored.
void RefuseUnused(const Planner& planner, const char* option, bool used,
                  bool (*selected)(const Planner&)) {
  if (used) return;
  throw InvalidInput(std::string(option) + " does not apply to algorithm '" +
                     planner.name + "'; it applies to " +
                     PlannerNamesWhere(selected));
}

// Between iterations: a pending Ctrl-C (or any signal whose Python handler
// raises) ends the run by that exception.
void CheckSignals(int, double) {
  py::gil_scoped_acquire acquired;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

bool IsDiscounted(const Planner& p) {
  return p.criterion == PlanningCriterion::kDiscounted;
}
bool IsFiniteHorizon(const Planner& p) {
  return p.criterion == PlanningCriterion::kFiniteHorizon;
}
bool IsAverageReward(const Planner& p) {
  return p.criterion == PlanningCriterion::kAverageReward;
}

std::shared_ptr<Solution> Solve(
    const Mdp& mdp, const std::string& algorithm, std::optional<double> gamma,
    std::optional<double> tolerance, std::optional<double> epsilon,
    std::optional<int> max_iterations, std::optional<int> evaluation_sweeps,
    std::optional<int> horizon, std::optional<double> aperiodicity,
    std::optional<int> threads, std::optional<DeterministicPolicy> initial,
    std::optional<std::string> lp_backend, std::optional<std::string> lp_method,
    std::optional<int> lp_iteration_limit, std::optional<double> lp_time_limit,
    std::optional<double> tie_tolerance, bool q_values) {
  const Planner& planner = FindPlanner(algorithm);
  PlanningOptions options;
  if (gamma) {
    RefuseUnused(planner, "gamma", !IsAverageReward(planner),
                 [](const Planner& p) { return !IsAverageReward(p); });
    options.gamma = *gamma;
  }
  if (horizon) {
    RefuseUnused(planner, "horizon", IsFiniteHorizon(planner), IsFiniteHorizon);
    options.horizon = *horizon;
  } else if (IsFiniteHorizon(planner)) {
    throw InvalidInput("algorithm 'finite-horizon' needs a horizon");
  }
  if (aperiodicity) {
    RefuseUnused(planner, "aperiodicity", IsAverageReward(planner),
                 IsAverageReward);
    options.aperiodicity = *aperiodicity;
  }
  if (tolerance) {
    RefuseUnused(
        planner, "tolerance", planner.tolerance_meaning != nullptr,
        [](const Planner& p) { return p.tolerance_meaning != nullptr; });
    options.tolerance = *tolerance;
  }
  if (max_iterations) {
    RefuseUnused(planner, "max_iterations", planner.uses_max_iterations,
                 [](const Planner& p) { return p.uses_max_iterations; });
    options.max_iterations = *max_iterations;
  }
  if (evaluation_sweeps) {
    RefuseUnused(planner, "evaluation_sweeps", planner.uses_evaluation_sweeps,
                 [](const Planner& p) { return p.uses_evaluation_sweeps; });
    options.evaluation_sweeps = *evaluation_sweeps;
  }
  const auto needs_lp = [](const Planner& p) { return p.needs_lp_solver; };
  if (lp_backend) {
    RefuseUnused(planner, "lp_backend", planner.needs_lp_solver, needs_lp);
  }
  if (lp_method) {
    RefuseUnused(planner, "lp_method", planner.needs_lp_solver, needs_lp);
  }
  if (lp_iteration_limit) {
    RefuseUnused(planner, "lp_iteration_limit", planner.needs_lp_solver,
                 needs_lp);
  }
  if (lp_time_limit) {
    RefuseUnused(planner, "lp_time_limit", planner.needs_lp_solver, needs_lp);
  }
  if (q_values) {
    RefuseUnused(planner, "q_values", IsDiscounted(planner), IsDiscounted);
  }
  if (tie_tolerance) options.tie_tolerance = *tie_tolerance;
  if (epsilon) {
    RefuseUnused(planner, "epsilon", IsDiscounted(planner), IsDiscounted);
    if (tolerance) {
      throw InvalidInput(
          "tolerance does not apply with epsilon, which replaces it");
    }
    options.epsilon = *epsilon;
  }
  if (threads) {
    RefuseUnused(planner, "threads", planner.uses_threads,
                 [](const Planner& p) { return p.uses_threads; });
    options.threads = *threads;
  }
  if (initial) {
    RefuseUnused(planner, "initial_policy", planner.uses_initial_policy,
                 [](const Planner& p) { return p.uses_initial_policy; });
    options.initial_policy = std::move(*initial);
  }
  options.on_iteration = CheckSignals;

  auto solution = std::make_shared<Solution>();
  std::unique_ptr<LpSolver> solver;
  PlannerLp lp;
  if (planner.needs_lp_solver) {
    solution->lp_backend =
        lp_backend ? *lp_backend : AvailableLpBackends().front();
    solver = CreateLpSolver(solution->lp_backend);
    solution->lp.emplace();
    lp.solver = solver.get();
    lp.result = &*solution->lp;
    lp.options = ToLpOptions(lp_method, lp_iteration_limit, lp_time_limit);
  }
  solution->num_actions = mdp.num_actions();
  py::gil_scoped_release released;
  static_cast<PlanningResult&>(*solution) =
      RunPlanner(planner, mdp, options, lp);
  if (q_values) {
    solution->q_s_a = QValues(mdp, solution->values, options.gamma);
    solution->action_gaps =
        ActionGaps(mdp, solution->q_s_a, options.tie_tolerance);
  }
  return solution;
}

std::shared_ptr<QValueTable> QValuesOf(const Mdp& mdp, const Reals& values,
                                       double gamma, double tie_tolerance) {
  if (values.ndim() != 1) {
    throw InvalidInput(internal::StrFormat(
        "values must be 1-dimensional, one per state, got %zd dimensions",
        values.ndim()));
  }
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw InvalidInput("gamma must be in [0, 1], got " +
                       internal::FormatNumber(gamma));
  }
  if (!(tie_tolerance >= 0.0)) {
    throw InvalidInput("tie_tolerance must be >= 0, got " +
                       internal::FormatNumber(tie_tolerance));
  }
  const std::span<const double> v(values.data(),
                                  static_cast<size_t>(values.shape(0)));
  for (size_t s = 0; s < v.size(); ++s) {
    if (!std::isfinite(v[s])) {
      throw InvalidInput(
          internal::StrFormat("values: state %zu: %s is not finite", s,
                              internal::FormatNumber(v[s]).c_str()));
    }
  }
  auto table = std::make_shared<QValueTable>();
  table->num_actions = mdp.num_actions();
  py::gil_scoped_release released;
  table->q_s_a = QValues(mdp, v, gamma);  // checks the length
  table->action_gaps = ActionGaps(mdp, table->q_s_a, tie_tolerance);
  return table;
}

// A state-major vector member as an (S, A) read-only view, or None when it
// is empty (not asked for).
template <auto kMember, typename Owner>
py::object StateMatrixOrNone(py::object self) {
  if ((self.cast<const Owner&>().*kMember).empty()) return py::none();
  return StateMatrixView<kMember, Owner>(self);
}

// A vector member as a read-only view, or None when it is empty.
template <auto kMember, typename Owner>
py::object ViewOrNone(py::object self) {
  if ((self.cast<const Owner&>().*kMember).empty()) return py::none();
  return MemberView<kMember, Owner>(self);
}

// Each stage of a vector of vectors as a read-only view kept alive by `self`.
template <auto kMember, typename Owner>
py::list StageViews(py::object self) {
  py::list stages;
  for (const auto& stage : self.cast<const Owner&>().*kMember) {
    stages.append(ReadOnlyView(std::span(stage.data(), stage.size()), self));
  }
  return stages;
}

}  // namespace

LpOptions ToLpOptions(const std::optional<std::string>& method,
                      std::optional<int> iteration_limit,
                      std::optional<double> time_limit) {
  LpOptions options;
  if (method) options.method = ParseLpMethod(*method);
  if (iteration_limit) {
    if (*iteration_limit < 0) {
      throw InvalidInput(internal::StrFormat(
          "lp_iteration_limit must be >= 0, got %d", *iteration_limit));
    }
    options.iteration_limit = *iteration_limit;
  }
  if (time_limit) {
    if (!(*time_limit >= 0.0)) {
      throw InvalidInput("lp_time_limit must be >= 0, got " +
                         internal::FormatNumber(*time_limit));
    }
    options.time_limit_seconds = *time_limit;
  }
  return options;
}

void BindPlanning(py::module_& module) {
  py::class_<Summary>(module, "Summary", R"doc(
How an algorithm stopped, with a-posteriori bounds that hold for the values it
returned (NaN where none exists): ||V - V*|| <= value_error_bound and
||V^pi - V*|| <= policy_loss_bound.
)doc")
      .def_property_readonly("termination",
                             [](const Summary& summary) {
                               return TerminationName(summary.termination);
                             })
      .def_readonly("message", &Summary::message)
      .def_readonly("algorithm", &Summary::algorithm)
      .def_readonly("iterations", &Summary::iterations)
      .def_readonly("last_change", &Summary::last_change)
      .def_property_readonly("change_history",
                             MemberView<&Summary::change_history, Summary>,
                             "The change of each iteration, a read-only view.")
      .def_readonly("bellman_residual", &Summary::bellman_residual)
      .def_readonly("value_error_bound", &Summary::value_error_bound)
      .def_readonly("policy_loss_bound", &Summary::policy_loss_bound)
      .def_readonly("seconds", &Summary::seconds)
      .def_property_readonly("converged", &Summary::converged)
      .def("brief_report", &Summary::BriefReport)
      .def("full_report", &Summary::FullReport)
      .def("__repr__", [](const Summary& summary) {
        return "<Summary " + summary.BriefReport() + ">";
      });

  py::class_<LpResult>(module, "LpResult")
      .def_property_readonly(
          "status", [](const LpResult& lp) { return LpStatusName(lp.status); })
      .def_readonly("message", &LpResult::message)
      .def_readonly("objective", &LpResult::objective)
      .def_readonly("iterations", &LpResult::iterations)
      .def_readonly("seconds", &LpResult::seconds);

  py::class_<Solution, std::shared_ptr<Solution>>(module, "Solution", R"doc(
What solve() returns: `values` (V by state, 0 on terminal states) and `policy`
(greedy in V, ties to the lowest action) as read-only numpy views of memory
the solution owns, and the `summary`; `lp` is the LP backend's outcome for
the lp planner, else None.
)doc")
      .def_property_readonly("values",
                             MemberView<&PlanningResult::values, Solution>)
      .def_property_readonly("policy",
                             MemberView<&PlanningResult::policy, Solution>)
      .def_readonly("summary", &Solution::summary)
      .def_property_readonly(
          "stage_values", StageViews<&PlanningResult::stage_values, Solution>,
          "finite-horizon: the values with H, H-1, ..., 0 "
          "steps to go (the last the terminal values), "
          "read-only views; else empty.")
      .def_property_readonly(
          "stage_policies",
          StageViews<&PlanningResult::stage_policies, Solution>,
          "finite-horizon: the policy of each decision; else empty.")
      .def_property_readonly(
          "q_values", StateMatrixOrNone<&Solution::q_s_a, Solution>,
          "With q_values=True: Q(s, a) of `values`, an (S, A) read-only "
          "view; else None.")
      .def_property_readonly(
          "action_gaps", ViewOrNone<&Solution::action_gaps, Solution>,
          "With q_values=True: each state's best Q minus its second best (0 "
          "on a tie within tie_tolerance); else None.")
      .def_readonly("gain_lower", &Solution::gain_lower,
                    "relative-value-iteration: the certified interval "
                    "[gain_lower, gain_upper] of the optimal average reward "
                    "(values are the bias); else NaN.")
      .def_readonly("gain_upper", &Solution::gain_upper)
      .def_property_readonly("lp_backend",
                             [](const Solution& solution) -> py::object {
                               if (!solution.lp) return py::none();
                               return py::str(solution.lp_backend);
                             })
      .def_property_readonly("lp", [](const Solution& solution) -> py::object {
        if (!solution.lp) return py::none();
        return py::cast(*solution.lp);
      });

  py::class_<QValueTable, std::shared_ptr<QValueTable>>(module, "QValues",
                                                        R"doc(
What q_values() returns: `q` (S, A), Q(s, a) = r(s, a) + gamma P V, and
`action_gaps` (S,), read-only views of memory the object owns.
)doc")
      .def_property_readonly(
          "q", StateMatrixOrNone<&QValueTable::q_s_a, QValueTable>)
      .def_property_readonly(
          "action_gaps", MemberView<&QValueTable::action_gaps, QValueTable>);

  module.def(
      "_solve", &Solve, py::arg("mdp"), py::arg("algorithm"), py::arg("gamma"),
      py::arg("tolerance"), py::arg("epsilon"), py::arg("max_iterations"),
      py::arg("evaluation_sweeps"), py::arg("horizon"), py::arg("aperiodicity"),
      py::arg("threads"), py::arg("initial_policy"), py::arg("lp_backend"),
      py::arg("lp_method"), py::arg("lp_iteration_limit"),
      py::arg("lp_time_limit"), py::arg("tie_tolerance"), py::arg("q_values"));
  module.def("_q_values", &QValuesOf, py::arg("mdp"), py::arg("values"),
             py::arg("gamma"), py::arg("tie_tolerance"));
  module.def("_planners", [] {
    std::vector<std::pair<std::string, std::string>> planners;
    for (const Planner& planner : Planners()) {
      const char* criterion = IsDiscounted(planner)      ? "discounted"
                              : IsFiniteHorizon(planner) ? "finite-horizon"
                                                         : "average-reward";
      planners.emplace_back(planner.name, criterion);
    }
    return planners;
  });
  module.def("_lp_backends", &AvailableLpBackends);
}

}  // namespace bellman::python
