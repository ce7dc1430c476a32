// Inverse RL and policy evaluation from Python: the Ng & Russell LP on any LP
// backend, and every evaluation method of the registry.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/algorithms/evaluation_methods.h"
#include "bellman/algorithms/learning/control.h"
#include "bellman/algorithms/learning/estimator_comparison.h"
#include "bellman/algorithms/learning/policy_gradient.h"
#include "bellman/algorithms/learning/simulation.h"
#include "bellman/algorithms/lp/irl.h"
#include "bellman/algorithms/study.h"
#include "bellman/backends/lp_registry.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/policy.h"
#include "bellman/python/bindings/bindings.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/cli/policy_source.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/tools/report/study_report.h"

namespace bellman::python {
namespace {

using Actions = py::array_t<int64_t, py::array::c_style | py::array::forcecast>;
using Reals = py::array_t<double, py::array::c_style | py::array::forcecast>;

DeterministicPolicy ToDeterministic(const Mdp& mdp, const Actions& actions) {
  if (actions.ndim() != 1 || actions.shape(0) != mdp.num_shown_states()) {
    throw InvalidInput(internal::StrFormat(
        "a deterministic policy needs one action for each of the %d states",
        mdp.num_shown_states()));
  }
  DeterministicPolicy policy(mdp.num_states(), 0);
  for (int s = 0; s < mdp.num_shown_states(); ++s) {
    const int64_t a = actions.data()[s];
    if (a < 0 || a >= mdp.num_actions()) {
      throw InvalidInput(internal::StrFormat(
          "policy: state %d: action %lld out of range [0, %d)", s,
          static_cast<long long>(a), mdp.num_actions()));
    }
    policy[s] = static_cast<int>(a);
  }
  return policy;
}

// A policy as an (S,) array of actions or an (S, A) array of probabilities.
StochasticPolicy ToStochastic(const Mdp& mdp, const py::array& given) {
  if (given.ndim() == 1) {
    return StochasticPolicy::FromDeterministic(
        ToDeterministic(mdp, given.cast<Actions>()), mdp.num_actions());
  }
  const auto probabilities = given.cast<Reals>();
  if (probabilities.ndim() != 2 ||
      probabilities.shape(0) != mdp.num_shown_states() ||
      probabilities.shape(1) != mdp.num_actions()) {
    throw InvalidInput(
        internal::StrFormat("a stochastic policy needs shape (S, A) = (%d, %d)",
                            mdp.num_shown_states(), mdp.num_actions()));
  }
  StochasticPolicy policy(mdp.num_states(), mdp.num_actions());
  for (int s = 0; s < mdp.num_shown_states(); ++s) {
    std::span<double> row = policy.mutable_row(s);
    for (int a = 0; a < mdp.num_actions(); ++a) {
      row[a] = probabilities.at(s, a);
    }
  }
  policy.Validate(mdp);
  return policy;
}

std::unique_ptr<LpSolver> Backend(const std::optional<std::string>& name) {
  return CreateLpSolver(name ? *name : AvailableLpBackends().front());
}

IrlOptions ToIrlOptions(double gamma, double rmax, double l1,
                        const std::string& formulation) {
  IrlOptions options;
  options.gamma = gamma;
  options.rmax = rmax;
  options.l1 = l1;
  options.formulation = ParseIrlFormulation(formulation);
  return options;
}

std::shared_ptr<IrlResult> Irl(const Mdp& mdp, const Actions& expert,
                               double gamma, double rmax, double l1,
                               const std::string& formulation,
                               const std::optional<std::string>& lp_backend,
                               const std::optional<std::string>& lp_method,
                               std::optional<int> lp_iteration_limit,
                               std::optional<double> lp_time_limit) {
  const IrlOptions options = ToIrlOptions(gamma, rmax, l1, formulation);
  const DeterministicPolicy policy = ToDeterministic(mdp, expert);
  const std::unique_ptr<LpSolver> solver = Backend(lp_backend);
  const LpOptions lp =
      ToLpOptions(lp_method, lp_iteration_limit, lp_time_limit);
  py::gil_scoped_release released;
  return std::make_shared<IrlResult>(
      SolveIrl(mdp, policy, options, *solver, lp));
}

// The l1 weight above which the LP's answer is R = 0 (NaN where none was
// found), for choosing the points of a path.
double IrlThresholdOf(const Mdp& mdp, const Actions& expert, double gamma,
                      double rmax, const std::string& formulation,
                      const std::optional<std::string>& lp_backend,
                      const std::optional<std::string>& lp_method,
                      std::optional<int> lp_iteration_limit,
                      std::optional<double> lp_time_limit) {
  const IrlOptions options =
      ToIrlOptions(gamma, rmax, IrlOptions().l1, formulation);
  const DeterministicPolicy policy = ToDeterministic(mdp, expert);
  const std::unique_ptr<LpSolver> solver = Backend(lp_backend);
  const LpOptions lp =
      ToLpOptions(lp_method, lp_iteration_limit, lp_time_limit);
  py::gil_scoped_release released;
  return IrlL1Threshold(mdp, policy, options, *solver, lp).l1;
}

// The options of `bellman evaluate` beyond the method and its features, as
// Python passes them (a dict of those given, their types already checked),
// each refused where the command refuses it.
class EvaluationTuning {
 public:
  EvaluationTuning(const EvaluationMethod& method, py::dict given)
      : method_(method), given_(std::move(given)) {}

  // The value of `name` if given and it applies (`applies`, else the reason
  // `where` completes "applies only ...").
  template <typename T>
  std::optional<T> Take(const char* name, bool applies, const char* where) {
    if (!given_.contains(name)) return std::nullopt;
    if (!applies) {
      throw InvalidInput(std::string(name) + " applies only " + where +
                         ", not to method '" + method_.name + "'");
    }
    return given_[name].cast<T>();
  }

 private:
  const EvaluationMethod& method_;
  py::dict given_;
};

std::shared_ptr<TdResult> Evaluate(const Mdp& mdp, const py::array& policy,
                                   const std::string& method_name, double gamma,
                                   std::optional<std::string> features,
                                   std::optional<int64_t> samples,
                                   std::optional<uint64_t> seed, bool expected,
                                   py::dict tuning) {
  const EvaluationMethod& method = FindEvaluationMethod(method_name);
  EvaluationInputs inputs;
  inputs.online.gamma = gamma;
  if (features) {
    if (!method.uses_features) {
      throw InvalidInput("features do not apply to method '" +
                         std::string(method.name) +
                         "', which computes V^pi exactly");
    }
    inputs.features = ParseFeatureSpec(*features);
  }
  if (expected && !method.takes_expected) {
    throw InvalidInput("expected does not apply to method '" +
                       std::string(method.name) + "'");
  }
  inputs.expected = expected;
  const bool sampled = DrawsSamples(method, expected);
  if (samples && !sampled) {
    throw InvalidInput(std::string("samples does not apply to method '") +
                       method.name + "', which draws no samples" +
                       (expected ? " with expected=True" : ""));
  }
  // A network's initial weights are seeded too.
  if (seed && !sampled &&
      !(method.uses_features && !inputs.features.linear())) {
    throw InvalidInput(std::string("seed does not apply to method '") +
                       method.name + "', which draws no samples" +
                       (expected ? " with expected=True" : "") +
                       " and initialises no network");
  }
  if (samples) inputs.online.samples = *samples;
  if (seed) inputs.online.seed = *seed;

  const std::string name = method.name;
  EvaluationTuning take(method, std::move(tuning));
  OnlineTdOptions& online = inputs.online;
  const char* where_sampled =
      "where samples are drawn (method td, or fitted-td and lstd without "
      "expected=True)";
  if (auto nu = take.Take<std::string>("nu", sampled, where_sampled)) {
    online.state_distribution = ParseStateDistribution(*nu);
  }
  const bool episodes =
      sampled && online.state_distribution != StateDistribution::kUniform;
  if (auto horizon = take.Take<int>(
          "horizon", episodes,
          "where samples come from episodes (nu 'on-policy' or 'replay')")) {
    online.horizon = *horizon;
  }
  if (auto size =
          take.Take<int64_t>("buffer_size",
                             name == "td" && online.state_distribution ==
                                                 StateDistribution::kReplay,
                             "with method td and nu 'replay'")) {
    online.buffer_size = *size;
  }
  if (auto batch = take.Take<int>("batch", name == "td", "with method td")) {
    online.batch_size = *batch;
  }
  if (auto step =
          take.Take<double>("step_size", name == "td", "with method td")) {
    online.step_size = *step;
  }
  if (auto schedule = take.Take<std::string>("step_schedule", name == "td",
                                             "with method td")) {
    online.schedule = ParseStepSchedule(*schedule);
  }
  if (auto decay = take.Take<double>(
          "step_decay",
          name == "td" && online.schedule == StepSchedule::kDecaying,
          "with method td and step_schedule 'decaying'")) {
    online.decay_updates = *decay;
  }
  FittedTdOptions& fitted = inputs.fitted;
  if (auto loss = take.Take<std::string>("loss", name == "fitted-td",
                                         "with method fitted-td")) {
    fitted.loss = ParseRegressionLoss(*loss);
  }
  if (auto scale = take.Take<double>(
          "loss_scale",
          name == "fitted-td" && (fitted.loss == RegressionLoss::kHuber ||
                                  fitted.loss == RegressionLoss::kSoftL1),
          "with method fitted-td and loss 'huber' or 'soft-l1'")) {
    fitted.loss_scale = *scale;
  }
  if (auto tolerance = take.Take<double>("tolerance", name == "fitted-td",
                                         "with method fitted-td")) {
    fitted.tolerance = *tolerance;
  }
  if (auto outer = take.Take<int>("max_outer_iterations", name == "fitted-td",
                                  "with method fitted-td")) {
    fitted.max_outer_iterations = *outer;
  }
  if (auto ridge =
          take.Take<double>("ridge", name == "lstd", "with method lstd")) {
    inputs.lstd.ridge = *ridge;
  }
  const StochasticPolicy pi = ToStochastic(mdp, policy);
  py::gil_scoped_release released;
  return std::make_shared<TdResult>(RunEvaluation(method, mdp, pi, inputs));
}

// From a thread that released the GIL, between steps: a pending Ctrl-C ends
// the run by that exception.
void CheckPythonSignals() {
  py::gil_scoped_acquire acquired;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

// What pg() returns: the training's result with the finite-horizon optimum
// it is judged against.
struct PolicyGradientRun : PolicyGradientResult {
  double optimum = 0.0;
  int num_actions = 0;
};

struct PolicyGradientArguments {
  PolicyGradientOptions options;
  std::string estimator;
  std::string baseline;
  std::string ascent;
};

std::shared_ptr<PolicyGradientRun> TrainPg(
    const Mdp& mdp, PolicyGradientArguments arguments,
    std::optional<Reals> initial_theta, std::optional<Reals> state_baseline) {
  PolicyGradientOptions& options = arguments.options;
  options.estimator = ParseGradientEstimator(arguments.estimator);
  options.baseline = ParseBaselineSource(arguments.baseline);
  options.ascent = ParseAscent(arguments.ascent);
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  std::vector<double> baseline_s;
  if (state_baseline) {
    if (options.baseline != BaselineSource::kStateValues) {
      throw InvalidInput(
          "state_baseline applies only with baseline='state-values'");
    }
    if (state_baseline->ndim() != 1 || state_baseline->shape(0) != S) {
      throw InvalidInput(internal::StrFormat(
          "state_baseline needs one value for each of the %d states", S));
    }
    baseline_s.assign(state_baseline->data(), state_baseline->data() + S);
    options.state_baseline = baseline_s;
  } else if (options.baseline == BaselineSource::kStateValues) {
    throw InvalidInput("baseline='state-values' needs state_baseline");
  }
  std::vector<double> theta_s_a;
  if (initial_theta) {
    if (initial_theta->ndim() != 2 || initial_theta->shape(0) != S ||
        initial_theta->shape(1) != A) {
      throw InvalidInput(internal::StrFormat(
          "initial_theta needs shape (S, A) = (%d, %d)", S, A));
    }
    theta_s_a.assign(initial_theta->data(),
                     initial_theta->data() + static_cast<size_t>(S) * A);
  }
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  options.progress_every = 1;
  options.on_progress = [](int, double) { CheckPythonSignals(); };
  auto run = std::make_shared<PolicyGradientRun>();
  run->num_actions = A;
  py::gil_scoped_release released;
  run->optimum =
      ComputeFiniteHorizonOptimum(mdp, options.horizon, options.gamma)
          .objective;
  static_cast<PolicyGradientResult&>(*run) =
      TrainPolicyGradient(mdp, options, theta_s_a);
  // As `bellman pg`: the learned policy's J is the answer, even where the
  // curve recorded none.
  if (run->summary.answered() && std::isnan(run->exact_objective)) {
    run->exact_objective = ComputeExactPolicyGradient(
                               mdp, run->policy, options.horizon, options.gamma)
                               .objective;
  }
  return run;
}

// What pg_check() returns: the comparison, with the actions to shape its
// arrays by.
struct EstimatorCheck : EstimatorComparison {
  int num_actions = 0;
};

std::shared_ptr<EstimatorCheck> CheckEstimators(const Mdp& mdp, int horizon,
                                                double gamma, int episodes,
                                                const std::string& baseline,
                                                uint64_t seed) {
  PolicyGradientOptions options;
  options.horizon = horizon;
  options.gamma = gamma;
  options.episodes_per_step = episodes;
  options.baseline = ParseBaselineSource(baseline);
  if (options.baseline == BaselineSource::kStateValues) {
    throw InvalidInput(
        "baseline='state-values' does not apply to pg_check, which has no "
        "state values; use exact, td or none");
  }
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  auto check = std::make_shared<EstimatorCheck>();
  check->num_actions = mdp.num_actions();
  py::gil_scoped_release released;
  static_cast<EstimatorComparison&>(*check) = CompareGradientEstimators(
      mdp, horizon, gamma, episodes, options.baseline, seed);
  return check;
}

// The row of the estimator called `name`; InvalidInput listing the names
// for another.
const EstimatorComparison::Row& RowOf(const EstimatorComparison& comparison,
                                      const std::string& name) {
  const GradientEstimator estimator = ParseGradientEstimator(name);
  for (const auto& row : comparison.rows) {
    if (row.estimator == estimator) return row;
  }
  throw InvalidInput("no estimate of " + name);
}

// What simulate() returns.
struct SimulationRun : SimulationResult {
  std::string policy_source;
  std::string success;
};

std::shared_ptr<SimulationRun> Simulate(const Mdp& mdp,
                                        std::optional<py::array> policy,
                                        const SimulationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  auto run = std::make_shared<SimulationRun>();
  run->success = "entering " + GoalWords(mdp);
  StochasticPolicy pi(0, 0);
  if (policy) {
    pi = ToStochastic(mdp, *policy);
    run->policy_source = "given";
  } else {
    if (options.gamma == 1.0) {
      throw InvalidInput(
          "gamma=1 needs a policy: the default policy is planned by value "
          "iteration, which needs gamma < 1");
    }
    py::gil_scoped_release released;
    ChosenPolicy chosen = ChoosePolicy("", mdp, options.gamma);
    run->policy_source = chosen.source;
    pi = std::move(chosen.policy.probabilities);
  }
  py::gil_scoped_release released;
  static_cast<SimulationResult&>(*run) =
      SimulatePolicy(mdp, pi, GoalStates(mdp), options);
  return run;
}

// What learn() returns: the control run with Q* beside it.
struct ControlRun : ControlResult {
  std::vector<double> optimal_q_s_a;
  int num_actions = 0;
};

struct ControlArguments {
  ControlOptions options;
  std::string method;
  std::string start;
  std::string epsilon_decay;
  std::string learning_rate;
};

std::shared_ptr<ControlRun> Learn(const Mdp& mdp, ControlArguments arguments) {
  ControlOptions& options = arguments.options;
  options.method = ParseControlMethod(arguments.method);
  options.start = ParseEpisodeStart(arguments.start);
  options.epsilon.decay = ParseEpsilonDecay(arguments.epsilon_decay);
  options.learning_rate.rule = ParseLearningRateRule(arguments.learning_rate);
  // As `bellman learn`: the ramp's default is half of the run.
  if (options.epsilon.steps == 0.0) {
    options.epsilon.steps = std::max(1.0, 0.5 * options.steps);
  }
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  options.on_progress = [](int64_t) { CheckPythonSignals(); };
  auto run = std::make_shared<ControlRun>();
  run->num_actions = mdp.num_actions();
  py::gil_scoped_release released;
  run->optimal_q_s_a = OptimalQValues(mdp, options.gamma);
  options.reference_q_s_a = run->optimal_q_s_a;
  static_cast<ControlResult&>(*run) = LearnControl(mdp, options);
  return run;
}

// The course study of `mdp` (RunStudy, as `bellman report` runs it) written
// into the folder `out`: the command's own report. The folder is checked
// before the study and written only after it, so that the signal handlers
// that keep a half-written folder from staying behind are installed only
// while it is written, and Python's own hears Ctrl-C during the study.
std::string Report(const Mdp& mdp, const std::string& out,
                   const std::string& name, double gamma, uint64_t seed,
                   int pg_iterations, const std::string& pictures,
                   int threads) {
  if (!(gamma >= 0.0 && gamma < 1.0)) {
    throw InvalidInput("gamma must be in [0, 1), got " +
                       internal::FormatNumber(gamma));
  }
  if (pictures != "png" && pictures != "svg") {
    throw InvalidInput("pictures must be png or svg, got '" + pictures + "'");
  }
  const std::filesystem::path target = CheckedReportTarget(out, "out");
  StudyOptions options;
  options.gamma = gamma;
  options.seed = seed;
  options.pg_iterations = pg_iterations;
  options.threads = threads;
  options.on_stage_start = [](std::string_view) { CheckPythonSignals(); };
  options.on_training = [](int, int, std::string_view, int, int) {
    CheckPythonSignals();
  };
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  py::gil_scoped_release released;
  std::vector<std::unique_ptr<LpSolver>> backends;
  std::vector<const LpSolver*> solvers;
  for (const std::string& backend : AvailableLpBackends()) {
    backends.push_back(CreateLpSolver(backend));
    solvers.push_back(backends.back().get());
  }
  const StudyResult study = RunStudy(mdp, options, solvers);
  PendingFolder folder(target.string());
  WriteStudyReport(
      mdp, name, gamma, study,
      pictures == "png" ? PictureFormat::kPng : PictureFormat::kSvg, folder);
  folder.Keep();
  return target.string();
}

}  // namespace

void BindLearning(py::module_& module) {
  py::class_<IrlResult, std::shared_ptr<IrlResult>>(module, "IrlResult", R"doc(
One solve of Ng & Russell's LP: `reward` R(s) (read-only view), the LP's
`objective`, and the independent check that the expert is optimal under R
(`expert_optimal`, `min_advantage`); `solved` is False when the LP was not
optimal, with the reason in summary.message.
)doc")
      .def_property_readonly("reward",
                             MemberView<&IrlResult::reward, IrlResult>)
      .def_readonly("objective", &IrlResult::objective)
      .def_readonly("reward_l1_norm", &IrlResult::reward_l1_norm)
      .def_readonly("nonzeros", &IrlResult::nonzeros)
      .def_readonly("min_advantage", &IrlResult::min_advantage)
      .def_readonly("expert_optimal", &IrlResult::expert_optimal)
      .def_readonly("lp_backend", &IrlResult::lp_backend)
      .def_readonly("lp", &IrlResult::lp)
      .def_readonly("summary", &IrlResult::summary)
      .def_property_readonly("formulation",
                             [](const IrlResult& result) {
                               return IrlFormulationName(result.formulation);
                             })
      .def_property_readonly("solved", &IrlResult::solved);

  py::class_<TdResult, std::shared_ptr<TdResult>>(module, "EvaluationResult",
                                                  R"doc(
V^pi computed or learned: `values` f(s; theta) (0 on terminal states),
`parameters` theta, `state_weights` the distribution the samples came from,
`samples` used, and the `summary`.
)doc")
      .def_property_readonly("values", MemberView<&TdResult::values, TdResult>)
      .def_property_readonly("parameters",
                             MemberView<&TdResult::parameters, TdResult>)
      .def_property_readonly("state_weights",
                             MemberView<&TdResult::state_weights, TdResult>)
      .def_readonly("samples", &TdResult::samples)
      .def_readonly("summary", &TdResult::summary);

  PYBIND11_NUMPY_DTYPE(LearningCurvePoint, iteration, estimated_objective,
                       exact_objective);
  py::class_<PolicyGradientRun, std::shared_ptr<PolicyGradientRun>>(
      module, "PolicyGradientResult", R"doc(
What pg() returns: `theta` (S, A) the final softmax parameters and `policy`
(S, A) pi = softmax(theta), read-only views of memory the result owns;
`exact_objective` the learned policy's exact J, `optimum` the finite-horizon
optimum J* and `gap` J* - J; `learning_curve` a structured array (fields
iteration, estimated_objective, exact_objective; NaN where not recorded), a
view too; and the `summary`.
)doc")
      .def_property_readonly(
          "theta",
          StateMatrixView<&PolicyGradientResult::theta_s_a, PolicyGradientRun>)
      .def_property_readonly(
          "policy",
          [](py::object self) {
            const auto& run = self.cast<const PolicyGradientRun&>();
            const StochasticPolicy& pi = run.policy;
            return MatrixView(std::span(pi.row(0).data(),
                                        static_cast<size_t>(pi.num_states()) *
                                            pi.num_actions()),
                              pi.num_actions(), self);
          })
      .def_readonly("exact_objective", &PolicyGradientRun::exact_objective)
      .def_readonly("optimum", &PolicyGradientRun::optimum)
      .def_property_readonly("gap",
                             [](const PolicyGradientRun& run) {
                               return run.optimum - run.exact_objective;
                             })
      .def_property_readonly(
          "learning_curve",
          MemberView<&PolicyGradientResult::learning_curve, PolicyGradientRun>)
      .def_readonly("summary", &PolicyGradientRun::summary);

  py::class_<EstimatorCheck, std::shared_ptr<EstimatorCheck>>(
      module, "EstimatorCheck", R"doc(
What pg_check() returns: the exact gradient at the uniform policy
(`exact_gradient`, (S, A) view; `exact_objective`, `exact_gradient_norm`) and
per estimator (`estimators`: their names) its `estimate(name)` (S, A) view,
`error_norm(name)` ||g - grad J||, `relative_error(name)`, and
`total_variance(name)`, the trace of one episode's covariance (the variance
of the mean is that over `episodes`).
)doc")
      .def_property_readonly("exact_gradient",
                             [](py::object self) {
                               const auto& check =
                                   self.cast<const EstimatorCheck&>();
                               const auto& g = check.exact.gradient_s_a;
                               return MatrixView(std::span(g.data(), g.size()),
                                                 check.num_actions, self);
                             })
      .def_property_readonly(
          "exact_objective",
          [](const EstimatorCheck& check) { return check.exact.objective; })
      .def_readonly("exact_gradient_norm", &EstimatorCheck::exact_gradient_norm)
      .def_property_readonly(
          "estimators",
          [](const EstimatorCheck& check) {
            std::vector<std::string> names;
            for (const auto& row : check.rows) {
              names.push_back(GradientEstimatorName(row.estimator));
            }
            return names;
          })
      .def_property_readonly("episodes",
                             [](const EstimatorCheck& check) {
                               return check.rows.front().estimate.episodes;
                             })
      .def("estimate",
           [](py::object self, const std::string& name) {
             const auto& check = self.cast<const EstimatorCheck&>();
             const auto& mean = RowOf(check, name).estimate.mean_s_a;
             return MatrixView(std::span(mean.data(), mean.size()),
                               check.num_actions, self);
           })
      .def("error_norm",
           [](const EstimatorCheck& check, const std::string& name) {
             return RowOf(check, name).error_norm;
           })
      .def("relative_error",
           [](const EstimatorCheck& check, const std::string& name) {
             return RowOf(check, name).relative_error;
           })
      .def("total_variance",
           [](const EstimatorCheck& check, const std::string& name) {
             return RowOf(check, name).estimate.total_variance;
           });
  module.def("_pg_check", &CheckEstimators, py::arg("mdp"), py::arg("horizon"),
             py::arg("gamma"), py::arg("episodes"), py::arg("baseline"),
             py::arg("seed"));

  py::class_<SimulationRun, std::shared_ptr<SimulationRun>>(
      module, "SimulationResult", R"doc(
What simulate() returns: the success rate and the mean return with their
intervals (`success_rate`, `success_lower`, `success_upper`; `mean_return`,
`return_lower`, `return_upper`) against the exact values from the model
(`exact_success_probability`, `exact_truncated_value`, `exact_value`,
`truncation_bound`); `success` says what counts as one.
)doc")
      .def_readonly("episodes", &SimulationRun::episodes)
      .def_readonly("successes", &SimulationRun::successes)
      .def_property_readonly(
          "success_rate",
          [](const SimulationRun& run) { return run.success_rate.value; })
      .def_property_readonly(
          "success_lower",
          [](const SimulationRun& run) { return run.success_rate.lower; })
      .def_property_readonly(
          "success_upper",
          [](const SimulationRun& run) { return run.success_rate.upper; })
      .def_readonly("exact_success_probability",
                    &SimulationRun::exact_success_probability)
      .def_property_readonly(
          "mean_return",
          [](const SimulationRun& run) { return run.mean_return.value; })
      .def_property_readonly(
          "return_lower",
          [](const SimulationRun& run) { return run.mean_return.lower; })
      .def_property_readonly(
          "return_upper",
          [](const SimulationRun& run) { return run.mean_return.upper; })
      .def_readonly("return_standard_deviation",
                    &SimulationRun::return_standard_deviation)
      .def_readonly("exact_truncated_value",
                    &SimulationRun::exact_truncated_value)
      .def_readonly("exact_value", &SimulationRun::exact_value)
      .def_readonly("truncation_bound", &SimulationRun::truncation_bound)
      .def_readonly("mean_steps", &SimulationRun::mean_steps)
      .def_readonly("truncated", &SimulationRun::truncated)
      .def_readonly("policy_source", &SimulationRun::policy_source)
      .def_readonly("success", &SimulationRun::success);

  PYBIND11_NUMPY_DTYPE(ControlCurvePoint, step, epsilon, greedy_value, q_error);
  py::class_<ControlRun, std::shared_ptr<ControlRun>>(module, "ControlResult",
                                                      R"doc(
What learn() returns: `q` (S, A) the learned Q, `visits` (S, A) the updates
of each pair, `optimal_q` (S, A) Q* from planning, `policy` greedy in Q,
`greedy_value` its exact rho . V^pi, `curve` a structured array (fields step,
epsilon, greedy_value, q_error), all read-only views; `episodes` started and
the `summary`.
)doc")
      .def_property_readonly("q",
                             StateMatrixView<&ControlResult::q_s_a, ControlRun>)
      .def_property_readonly(
          "visits", StateMatrixView<&ControlResult::visits_s_a, ControlRun>)
      .def_property_readonly(
          "optimal_q", StateMatrixView<&ControlRun::optimal_q_s_a, ControlRun>)
      .def_property_readonly(
          "policy", MemberView<&ControlResult::greedy_policy, ControlRun>)
      .def_readonly("greedy_value", &ControlRun::greedy_value)
      .def_property_readonly("curve",
                             MemberView<&ControlResult::curve, ControlRun>)
      .def_readonly("episodes", &ControlRun::episodes)
      .def_readonly("summary", &ControlRun::summary);

  module.def(
      "_pg",
      [](const Mdp& mdp, int horizon, double gamma, int episodes,
         int iterations, double step_size, double step_decay,
         std::string estimator, std::string baseline, std::string ascent,
         double probability_floor, double step_limit, int exact_every,
         uint64_t seed, std::optional<Reals> initial_theta,
         std::optional<Reals> state_baseline) {
        PolicyGradientArguments arguments;
        PolicyGradientOptions& options = arguments.options;
        options.horizon = horizon;
        options.gamma = gamma;
        options.episodes_per_step = episodes;
        options.iterations = iterations;
        options.step_size = step_size;
        options.step_decay = step_decay;
        options.probability_floor = probability_floor;
        options.step_limit = step_limit;
        options.exact_objective_every = exact_every;
        options.seed = seed;
        arguments.estimator = std::move(estimator);
        arguments.baseline = std::move(baseline);
        arguments.ascent = std::move(ascent);
        return TrainPg(mdp, std::move(arguments), std::move(initial_theta),
                       std::move(state_baseline));
      },
      py::arg("mdp"), py::arg("horizon"), py::arg("gamma"), py::arg("episodes"),
      py::arg("iterations"), py::arg("step_size"), py::arg("step_decay"),
      py::arg("estimator"), py::arg("baseline"), py::arg("ascent"),
      py::arg("probability_floor"), py::arg("step_limit"),
      py::arg("exact_every"), py::arg("seed"), py::arg("initial_theta"),
      py::arg("state_baseline"));
  module.def("_pg_names", [] {
    return py::make_tuple(GradientEstimatorNames(), BaselineSourceNames(),
                          AscentNames());
  });
  module.def(
      "_simulate",
      [](const Mdp& mdp, std::optional<py::array> policy, double gamma,
         int64_t episodes, int max_steps, double confidence, uint64_t seed) {
        SimulationOptions options;
        options.gamma = gamma;
        options.episodes = episodes;
        options.max_steps = max_steps;
        options.confidence = confidence;
        options.seed = seed;
        return Simulate(mdp, std::move(policy), options);
      },
      py::arg("mdp"), py::arg("policy"), py::arg("gamma"), py::arg("episodes"),
      py::arg("max_steps"), py::arg("confidence"), py::arg("seed"));
  module.def(
      "_learn",
      [](const Mdp& mdp, std::string method, double gamma, int64_t steps,
         int max_episode_steps, std::string start, double initial_q,
         uint64_t seed, int curve_points, std::string epsilon_decay,
         double epsilon_start, double epsilon_end, double epsilon_steps,
         std::string learning_rate, double alpha, double alpha_power,
         double alpha_offset) {
        ControlArguments arguments;
        ControlOptions& options = arguments.options;
        options.gamma = gamma;
        options.steps = steps;
        options.max_episode_steps = max_episode_steps;
        options.initial_q = initial_q;
        options.seed = seed;
        options.curve_points = curve_points;
        options.epsilon.start = epsilon_start;
        options.epsilon.end = epsilon_end;
        options.epsilon.steps = epsilon_steps;
        options.learning_rate.scale = alpha;
        options.learning_rate.power = alpha_power;
        options.learning_rate.offset = alpha_offset;
        arguments.method = std::move(method);
        arguments.start = std::move(start);
        arguments.epsilon_decay = std::move(epsilon_decay);
        arguments.learning_rate = std::move(learning_rate);
        return Learn(mdp, std::move(arguments));
      },
      py::arg("mdp"), py::arg("method"), py::arg("gamma"), py::arg("steps"),
      py::arg("max_episode_steps"), py::arg("start"), py::arg("initial_q"),
      py::arg("seed"), py::arg("curve_points"), py::arg("epsilon_decay"),
      py::arg("epsilon_start"), py::arg("epsilon_end"),
      py::arg("epsilon_steps"), py::arg("learning_rate"), py::arg("alpha"),
      py::arg("alpha_power"), py::arg("alpha_offset"));
  module.def("_control_methods", &ControlMethodNames);
  module.def("_report", &Report, py::arg("mdp"), py::arg("out"),
             py::arg("name"), py::arg("gamma"), py::arg("seed"),
             py::arg("pg_iterations"), py::arg("pictures"), py::arg("threads"));

  module.def("_irl", &Irl, py::arg("mdp"), py::arg("expert"), py::arg("gamma"),
             py::arg("rmax"), py::arg("l1"), py::arg("formulation"),
             py::arg("lp_backend"), py::arg("lp_method"),
             py::arg("lp_iteration_limit"), py::arg("lp_time_limit"));
  module.def("_irl_threshold", &IrlThresholdOf, py::arg("mdp"),
             py::arg("expert"), py::arg("gamma"), py::arg("rmax"),
             py::arg("formulation"), py::arg("lp_backend"),
             py::arg("lp_method"), py::arg("lp_iteration_limit"),
             py::arg("lp_time_limit"));
  module.def("_evaluate", &Evaluate, py::arg("mdp"), py::arg("policy"),
             py::arg("method"), py::arg("gamma"), py::arg("features"),
             py::arg("samples"), py::arg("seed"), py::arg("expected"),
             py::arg("tuning"));
  module.def("_evaluation_methods", &EvaluationMethodNames);
}

}  // namespace bellman::python
