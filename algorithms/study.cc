#include "bellman/algorithms/study.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "bellman/algorithms/planning/threads.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

// a / b, and NaN when b is 0: a share of nothing.
double RelativeTo(double a, double b) {
  return b == 0.0 ? std::numeric_limits<double>::quiet_NaN() : a / b;
}

double Norm(std::span<const double> x) {
  double sum = 0.0;
  for (const double v : x) sum += v * v;
  return std::sqrt(sum);
}

// Runs `run` as `stage`, telling options' callbacks and adding its time.
template <typename Run>
void Stage(const char* stage, const StudyOptions& options, StudyResult& study,
           const Run& run) {
  if (options.on_stage_start) options.on_stage_start(stage);
  const Stopwatch stopwatch;
  run();
  const double seconds = stopwatch.Seconds();
  study.stage_seconds.push_back({stage, seconds});
  if (options.on_stage_end) options.on_stage_end(stage, seconds);
}

StudyPlanning Planning(const Mdp& mdp, double gamma, int threads) {
  StudyPlanning planning;
  planning.planners = StudyPlanners();
  for (const Planner* planner : planning.planners) {
    PlanningOptions options;
    options.gamma = gamma;
    options.threads = threads;
    planning.results.push_back(RunPlanner(*planner, mdp, options));
  }
  const PlanningResult& vi = planning.Of(PlanningAlgorithm::kValueIteration);
  const PlanningResult& pi = planning.Of(PlanningAlgorithm::kPolicyIteration);
  planning.vi_vs_pi = ComparePolicies(mdp, vi.policy, pi.policy, pi.values,
                                      gamma, kDefaultTieTolerance);
  return planning;
}

// The l1 path on `solver`, up to just past the threshold where R = 0 becomes
// optimal; left out, with the reason, where an LP of it fails.
void IrlPath(const Mdp& mdp, const LpSolver& solver, int max_states,
             StudyIrl& irl) {
  irl.path_backend = solver.name();
  if (mdp.num_states() > max_states) {
    irl.path_outcome = StudyPathOutcome::kTooLarge;
    return;
  }
  irl.threshold = IrlL1Threshold(mdp, irl.expert, irl.options, solver);
  irl.path_outcome = StudyPathOutcome::kFailed;
  if (!irl.threshold.found()) {
    irl.path_failure = irl.threshold.message;
    return;
  }
  constexpr int kPathPoints = 12;
  for (int k = 0; k < kPathPoints; ++k) {
    IrlOptions point = irl.options;
    point.l1 = 1.1 * irl.threshold.l1 * k / (kPathPoints - 1);
    const IrlResult result = SolveIrl(mdp, irl.expert, point, solver);
    if (!result.solved()) {
      irl.path.clear();
      irl.path_failure_l1 = point.l1;
      irl.path_failure = result.summary.message;
      return;
    }
    irl.path.push_back({point.l1, result.objective, result.reward_l1_norm});
  }
  irl.path_outcome = StudyPathOutcome::kWalked;
}

StudyIrl Irl(const Mdp& mdp, double gamma, const DeterministicPolicy& expert,
             std::span<const LpSolver* const> solvers, int max_path_states) {
  StudyIrl irl;
  irl.expert = expert;
  irl.options.gamma = gamma;
  const LpSolver* path_solver = nullptr;
  for (const LpSolver* solver : solvers) {
    StudyIrlRun run{
        solver->name(), SolveIrl(mdp, expert, irl.options, *solver), {}};
    irl.backends.push_back(run.backend);
    // A backend's failure is its outcome, reported beside the others'.
    if (!run.result.solved()) {
      irl.failed.push_back(std::move(run));
      continue;
    }
    run.result.reward = WithoutRoundOff(run.result.reward, irl.options);
    run.replanning =
        ReplanOnReward(mdp, expert, run.result.reward, irl.options);
    irl.solved.push_back(std::move(run));
    if (path_solver == nullptr) path_solver = solver;
  }
  // IRL optima are often not unique: the path is the first solver's own.
  if (path_solver != nullptr) IrlPath(mdp, *path_solver, max_path_states, irl);
  return irl;
}

// The richest of RankCompactFeatures whose design over the sampled states has
// full column rank and whose LSTD system is regular (full rank makes it so for
// almost every gamma, not all: the uniform nu is not pi's own). Each richer
// family goes into td.passed_over with the reason; on success *lstd holds its
// LSTD run.
void ChooseCompactFeatures(const Mdp& mdp, const TransitionTable& table,
                           std::span<const int> states,
                           const LstdOptions& options, TdResult* lstd,
                           StudyTd& td) {
  for (const RankedFeatures& candidate : RankCompactFeatures(mdp, states)) {
    std::string reason;
    if (candidate.rank.full()) {
      *lstd = RunLstd(mdp, table,
                      LinearValueFunction(BuildFeatures(candidate.spec, mdp)),
                      options);
      if (lstd->summary.termination != Termination::kFailed) {
        td.compact = candidate.spec;
        return;
      }
      reason = lstd->summary.message;
    } else {
      reason = internal::StrFormat(
          "its %s have rank %d over %s",
          internal::Counted(candidate.rank.features, "feature").c_str(),
          candidate.rank.rank,
          internal::Counted(static_cast<long long>(states.size()), "state")
              .c_str());
    }
    td.passed_over.push_back({candidate.spec.ToString(), reason});
  }
}

// "poly:3: why; poly:2: why" of td.passed_over.
std::string PassedOverText(const StudyTd& td) {
  std::string text;
  for (const StudyTd::PassedOver& entry : td.passed_over) {
    if (!text.empty()) text += "; ";
    text += entry.features + ": " + entry.reason;
  }
  return text;
}

StudyTd Td(const Mdp& mdp, double gamma, const DeterministicPolicy& expert,
           uint64_t seed, int threads) {
  StudyTd td;
  if (mdp.num_terminal_states() == mdp.num_states()) {
    td.skipped =
        "every state is terminal, so V^π = 0 and there is no state to sample";
    return td;
  }
  const StochasticPolicy pi =
      StochasticPolicy::FromDeterministic(expert, mdp.num_actions());
  td.samples = 200000;
  Rng rng(seed);
  const ReplayBuffer buffer = CollectSamples(
      mdp, pi, StateDistribution::kUniform, td.samples, /*horizon=*/1000, rng);
  const TransitionTable table = TabulateTransitions(buffer.transitions());
  const std::vector<double> nu = UniformOverNonTerminal(mdp);
  const std::vector<int> states = SampledStates(table, mdp.num_states());
  td.states_sampled = static_cast<int>(states.size());

  OnlineTdOptions online;
  online.gamma = gamma;
  online.samples = td.samples;
  online.seed = seed;
  LstdOptions lstd;
  lstd.gamma = gamma;
  FittedTdOptions fitted;
  fitted.gamma = gamma;
  TdResult compact_lstd;
  ChooseCompactFeatures(mdp, table, states, lstd, &compact_lstd, td);
  if (!td.compact) {
    td.no_compact_reason =
        mdp.grid() ? "no polynomial fits: " + PassedOverText(td)
                   : "the polynomials need a grid, and this model has none";
  }
  // The features here have a full-rank design, where every method is
  // well-posed: a failure is a fault, not a property of the model.
  const auto add = [&](const std::string& method, const std::string& features,
                       TdResult result) {
    if (result.summary.termination == Termination::kFailed) {
      throw InvalidInput(method + " with " + features +
                         " features: " + result.summary.message);
    }
    PredictionAssessment assessment =
        AssessPrediction(mdp, pi, result.values, nu, gamma, threads);
    td.runs.push_back(
        {method, features, std::move(result), std::move(assessment)});
  };
  const auto run_methods = [&](const FeatureSpec& spec,
                               const TdResult& lstd_result) {
    const AnyValueFunction f = BuildValueFunction(spec, mdp);
    // A step moves f(s) by mu_n |phi(s)|^2 times its TD error; at most half
    // of it, so that no update overshoots its target (with poly:3, whose
    // |phi|^2 reaches 10 in a corner, a step of 0.5 diverges on the 4x4 lake
    // at gamma = 0). Tabular steps stay 0.5.
    const FeatureMatrix& phi = std::get<LinearValueFunction>(f).features();
    double largest = 0.0;
    for (const int s : states) largest = std::max(largest, phi.SquaredNorm(s));
    OnlineTdOptions normalised = online;
    normalised.step_size = 0.5 / largest;
    add("online TD", spec.ToString(),
        RunOnlineTdOnBuffer(mdp, buffer, f, normalised));
    add("fitted TD (Ceres)", spec.ToString(),
        RunFittedTd(mdp, table, f, fitted));
    add("LSTD", spec.ToString(), lstd_result);
  };
  const FeatureSpec tabular_spec = ParseFeatureSpec("tabular");
  run_methods(
      tabular_spec,
      RunLstd(mdp, table, LinearValueFunction(BuildFeatures(tabular_spec, mdp)),
              lstd));
  if (td.compact) run_methods(*td.compact, compact_lstd);

  const AnyValueFunction tabular = BuildValueFunction(tabular_spec, mdp);
  for (const int64_t samples : {1000, 3000, 10000, 30000, 100000, 300000}) {
    OnlineTdOptions run = online;
    run.samples = samples;
    const TdResult result = RunOnlineTd(mdp, pi, tabular, run);
    const PredictionAssessment assessment =
        AssessPrediction(mdp, pi, result.values, nu, gamma, threads);
    td.error_curve.push_back(
        {samples, assessment.sup_error, assessment.nu_weighted_error});
  }
  return td;
}

// The course's three estimators, the one with the least variance last.
constexpr std::array kEstimators = {GradientEstimator::kFullReturn,
                                    GradientEstimator::kRewardToGo,
                                    GradientEstimator::kBaseline};

StudyPolicyGradient PolicyGradient(const Mdp& mdp,
                                   const StudyOptions& options) {
  StudyPolicyGradient study;
  study.episodes = 1000;
  study.options.seed = options.seed;
  study.options.iterations = options.pg_iterations;
  const PolicyGradientOptions& base = study.options;
  const StochasticPolicy uniform = UniformOverAvailableActions(mdp);
  const ExactPolicyGradient exact =
      ComputeExactPolicyGradient(mdp, uniform, base.horizon);
  Rng rng(options.seed);
  std::vector<Episode> episodes;
  for (int k = 0; k < study.episodes; ++k) {
    episodes.push_back(SampleEpisode(mdp, uniform, base.horizon, rng));
  }
  study.exact_gradient_norm = Norm(exact.gradient_s_a);
  for (const GradientEstimator estimator : kEstimators) {
    const Baseline baseline =
        estimator == GradientEstimator::kBaseline
            ? Baseline::TimeValues(exact.values_t_s, mdp.num_states())
            : Baseline();
    const GradientEstimate estimate =
        EstimatePolicyGradient(mdp, uniform, episodes, estimator, baseline);
    std::vector<double> difference = estimate.mean_s_a;
    for (size_t i = 0; i < difference.size(); ++i) {
      difference[i] -= exact.gradient_s_a[i];
    }
    const double distance = Norm(difference);
    study.estimates.push_back({estimator, distance,
                               RelativeTo(distance, study.exact_gradient_norm),
                               estimate.total_variance});
  }

  study.optimum = ComputeFiniteHorizonOptimum(mdp, base.horizon).objective;
  const int runs = static_cast<int>(kEstimators.size());
  for (const GradientEstimator estimator : kEstimators) {
    const int index = static_cast<int>(study.training.size()) + 1;
    const std::string name = GradientEstimatorName(estimator);
    PolicyGradientOptions run = base;
    run.estimator = estimator;
    if (options.on_training) {
      options.on_training(index, runs, name, 0, run.iterations);
      run.on_progress = [&](int steps, double) {
        options.on_training(index, runs, name, steps, run.iterations);
      };
    }
    StudyTraining training{estimator, TrainPolicyGradient(mdp, run), 0.0, 0.0};
    training.gap = study.optimum - training.result.exact_objective;
    training.relative_gap = RelativeTo(training.gap, std::abs(study.optimum));
    study.training.push_back(std::move(training));
  }
  return study;
}

void AddChecks(StudyResult& study) {
  for (const PlanningResult& result : study.planning.results) {
    const Summary& summary = result.summary;
    study.checks.push_back(
        {summary.algorithm + " converged within its iteration limit",
         summary.converged(), static_cast<double>(summary.iterations),
         static_cast<double>(PlanningOptions{}.max_iterations)});
  }
  const IrlOptions& irl = study.irl.options;
  for (const StudyIrlRun& run : study.irl.solved) {
    study.checks.push_back(
        {"IRL on " + run.backend +
             ": the expert is optimal under R (least advantage >= "
             "-tolerance x rmax)",
         run.result.expert_optimal, run.result.min_advantage,
         -irl.tolerance * irl.rmax});
  }
  for (const StudyTdRun& run : study.td.runs) {
    study.checks.push_back({run.method + ", " + run.features +
                                ": sup error <= the bound c / (1 - gamma)",
                            run.assessment.bound_holds,
                            run.assessment.sup_error, run.assessment.bound});
  }
}

}  // namespace

bool StudyOptions::IsValid(std::string* error) const {
  if (!(gamma >= 0.0 && gamma < 1.0)) {
    *error = "gamma must be in [0, 1), got " + internal::FormatNumber(gamma);
    return false;
  }
  if (pg_iterations < 1) {
    *error = internal::StrFormat("pg_iterations must be at least 1, got %d",
                                 pg_iterations);
    return false;
  }
  if (max_path_states < 0) {
    *error = internal::StrFormat("max_path_states must be >= 0, got %d",
                                 max_path_states);
    return false;
  }
  return ThreadSettingIsValid(threads, error);
}

const PlanningResult& StudyPlanning::Of(std::string_view name) const {
  for (size_t i = 0; i < planners.size(); ++i) {
    if (planners[i]->name == name) return results[i];
  }
  throw std::logic_error("the study did not run " + std::string(name));
}

std::vector<const Planner*> StudyPlanners() {
  std::vector<const Planner*> planners;
  for (const Planner& planner : Planners()) {
    if (!planner.needs_lp_solver &&
        planner.criterion == PlanningCriterion::kDiscounted) {
      planners.push_back(&planner);
    }
  }
  return planners;
}

StudyResult RunStudy(const Mdp& mdp, const StudyOptions& options,
                     std::span<const LpSolver* const> solvers) {
  std::string error;
  if (!options.IsValid(&error)) throw InvalidInput(error);
  StudyResult study;
  study.gamma = options.gamma;
  Stage(kStudyPlanning, options, study, [&] {
    study.planning = Planning(mdp, options.gamma, options.threads);
  });
  // The expert of IRL and the policy TD evaluates: value iteration's.
  const DeterministicPolicy& expert =
      study.planning.Of(PlanningAlgorithm::kValueIteration).policy;
  Stage(kStudyIrl, options, study, [&] {
    study.irl =
        Irl(mdp, options.gamma, expert, solvers, options.max_path_states);
  });
  Stage(kStudyTd, options, study, [&] {
    study.td = Td(mdp, options.gamma, expert, options.seed, options.threads);
  });
  Stage(kStudyPolicyGradient, options, study,
        [&] { study.policy_gradient = PolicyGradient(mdp, options); });
  AddChecks(study);
  return study;
}

}  // namespace bellman
