#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "bellman/algorithms/learning/policy_gradient.h"
#include "bellman/algorithms/planning/sampling.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/json_fields.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/cli/plot_option.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/drawing/picture.h"
#include "bellman/tools/drawing/render.h"
#include "bellman/tools/drawing/study_pictures.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/tools/process/progress.h"

namespace bellman {
namespace po = boost::program_options;
namespace {

// The learning curve is printed at about this many points in text.
constexpr int kCurveLines = 10;

// The 2-norm, scaled by the largest entry so that gradients beyond 1e154,
// whose squares overflow, still have one.
double Norm(const std::vector<double>& v) {
  double largest = 0.0;
  for (const double x : v) largest = std::max(largest, std::abs(x));
  if (largest == 0.0 || !std::isfinite(largest)) return largest;
  double sum = 0.0;
  for (const double x : v) sum += (x / largest) * (x / largest);
  return largest * std::sqrt(sum);
}

std::vector<std::vector<double>> PolicyRows(const StochasticPolicy& policy) {
  std::vector<std::vector<double>> rows;
  for (int s = 0; s < policy.num_states(); ++s) {
    const std::span<const double> pi = policy.row(s);
    rows.emplace_back(pi.begin(), pi.end());
  }
  return rows;
}

// A number of the --check table. Squares of large gradients can exceed a
// double where the gradients do not: "inf" would read as an infinite
// variance, so it says what happened instead; a relative error without an
// exact gradient to divide by is none.
std::string Cell(double value) {
  if (std::isinf(value)) return "overflow";
  if (std::isnan(value)) return "none";
  return internal::StrFormat("%.4g", value);
}

// --check: the exact V_t, or a TD baseline learned from episodes sampled
// before (and independent of) those it is applied to.
Baseline ChooseBaseline(BaselineSource baseline, int num_states,
                        const ExactPolicyGradient& exact,
                        const std::vector<double>& td_values_s) {
  if (baseline == BaselineSource::kExact) {
    return Baseline::TimeValues(exact.values_t_s, num_states);
  }
  if (baseline == BaselineSource::kTd) {
    return Baseline::StateValues(td_values_s);
  }
  return Baseline();
}

// Only eq. 10 subtracts a baseline; the others ignore --baseline.
bool UsesBaseline(const PolicyGradientOptions& options) {
  return options.estimator == GradientEstimator::kBaseline &&
         options.baseline != BaselineSource::kNone;
}

std::string BaselineText(const PolicyGradientOptions& options) {
  return UsesBaseline(options)
             ? std::string(BaselineSourceName(options.baseline)) + " baseline"
             : "no baseline";
}

std::string TrainText(const LoadedModel& model,
                      const PolicyGradientOptions& options,
                      const PolicyGradientResult& result, double optimum,
                      bool ascii) {
  const Mdp& mdp = model.mdp;
  std::string text = internal::StrFormat(
      "%s: %d states, %d actions, horizon %d, gamma %s\n"
      "policy gradient: %s estimator, %s, %s ascent, %d episodes "
      "per step, step size %s\n\n",
      model.name.c_str(), mdp.num_shown_states(), mdp.num_actions(),
      options.horizon, internal::FormatNumber(options.gamma).c_str(),
      GradientEstimatorName(options.estimator), BaselineText(options).c_str(),
      AscentName(options.ascent), options.episodes_per_step,
      internal::FormatNumber(options.step_size).c_str());
  text += "Learning curve\n  iteration  estimated J      exact J\n";
  const int every = std::max(1, options.iterations / kCurveLines);
  for (const LearningCurvePoint& point : result.learning_curve) {
    if (point.iteration % every != 0 && point.iteration != options.iterations) {
      continue;
    }
    text += internal::StrFormat(
        "  %9d  %11s  %11s\n", point.iteration,
        std::isnan(point.estimated_objective)
            ? "-"
            : internal::StrFormat("%.4f", point.estimated_objective).c_str(),
        std::isnan(point.exact_objective)
            ? "-"
            : internal::StrFormat("%.4f", point.exact_objective).c_str());
  }
  text += "\n";
  const DeterministicPolicy actions = MostLikelyActions(result.policy);
  if (mdp.grid() && mdp.grid()->cols <= kMaxDrawnColumns) {
    text += "Learned policy, most likely action (" +
            PolicyGridKey(*mdp.grid()) + ")\n" +
            RenderPolicyGrid(mdp, actions, ascii) + "\n";
  }
  const double relative_gap =
      (optimum - result.exact_objective) / std::abs(optimum);
  text += internal::StrFormat(
      "exact J of the learned policy %.6f; finite-horizon optimum %.6f; %s\n",
      result.exact_objective, optimum,
      std::isfinite(relative_gap)
          ? internal::StrFormat("gap %.2f%%", 100.0 * relative_gap).c_str()
          : "no relative gap to an optimum of 0");
  text += result.summary.BriefReport() + "\n";
  return text;
}

nlohmann::json TrainJson(const LoadedModel& model,
                         const PolicyGradientOptions& options,
                         const PolicyGradientResult& result, double optimum,
                         bool timings) {
  const int A = model.mdp.num_actions();
  nlohmann::json json = ModelJson(model);
  nlohmann::json curve = nlohmann::json::array();
  for (const LearningCurvePoint& point : result.learning_curve) {
    curve.push_back(
        {{"iteration", point.iteration},
         {"estimated_objective", NumberOrNull(point.estimated_objective)},
         {"exact_objective", NumberOrNull(point.exact_objective)}});
  }
  json.update({
      {"mode", "train"},
      {"horizon", options.horizon},
      {"gamma", options.gamma},
      {"estimator", GradientEstimatorName(options.estimator)},
      {"baseline",
       UsesBaseline(options) ? BaselineSourceName(options.baseline) : "none"},
      {"ascent", AscentName(options.ascent)},
      {"episodes_per_step", options.episodes_per_step},
      {"iterations", options.iterations},
      {"step_size", options.step_size},
      {"step_decay", options.step_decay},
      {"step_limit", options.step_limit},
      {"seed", options.seed},
      {"learning_curve", curve},
      {"exact_objective", NumberOrNull(result.exact_objective)},
      {"optimum", optimum},
      {"gap", NumberOrNull(optimum - result.exact_objective)},
      {"relative_gap",
       NumberOrNull((optimum - result.exact_objective) / std::abs(optimum))},
      {"theta", ShownStates(model.mdp, result.theta_s_a, A)},
      {"policy", ShownStates(model.mdp, PolicyRows(result.policy))},
      {"most_likely_actions",
       ShownStates(model.mdp, MostLikelyActions(result.policy))},
  });
  if (timings) {
    json["seconds"] = result.summary.seconds;
    json["build_seconds"] = model.build_seconds;
  }
  return json;
}

// The three estimators on the same episodes at theta = 0, against the exact
// gradient.
std::string Check(const LoadedModel& model,
                  const PolicyGradientOptions& options,
                  const OutputOptions& output) {
  const std::string baseline_name = BaselineSourceName(options.baseline);
  const Stopwatch stopwatch;
  const Mdp& mdp = model.mdp;
  const int S = mdp.num_states();
  const StochasticPolicy policy = UniformOverAvailableActions(mdp);
  const ExactPolicyGradient exact =
      ComputeExactPolicyGradient(mdp, policy, options.horizon, options.gamma);
  Rng rng(options.seed);
  std::vector<double> td_values_s;
  std::vector<Episode> episodes;
  if (options.baseline == BaselineSource::kTd) {
    for (int k = 0; k < options.episodes_per_step; ++k) {
      episodes.push_back(SampleEpisode(mdp, policy, options.horizon, rng));
    }
    td_values_s =
        LearnTdBaseline(mdp, episodes, options.horizon, options.gamma);
    episodes.clear();
  }
  for (int k = 0; k < options.episodes_per_step; ++k) {
    episodes.push_back(SampleEpisode(mdp, policy, options.horizon, rng));
  }
  const Baseline baseline =
      ChooseBaseline(options.baseline, S, exact, td_values_s);
  const double exact_norm = Norm(exact.gradient_s_a);
  nlohmann::json rows = nlohmann::json::array();
  std::string table =
      internal::StrFormat("  %-13s %12s %12s %14s %14s\n", "estimator",
                          "|g - grad|", "relative", "total var", "var of mean");
  for (const std::string& name : GradientEstimatorNames()) {
    const GradientEstimate estimate = EstimatePolicyGradient(
        mdp, policy, episodes, ParseGradientEstimator(name), baseline,
        options.gamma);
    std::vector<double> difference = estimate.mean_s_a;
    for (size_t i = 0; i < difference.size(); ++i) {
      difference[i] -= exact.gradient_s_a[i];
    }
    const double error = Norm(difference);
    const double relative = exact_norm > 0.0 ? error / exact_norm : NAN;
    rows.push_back(
        {{"estimator", name},
         {"error_norm", NumberOrNull(error)},
         {"relative_error", NumberOrNull(relative)},
         {"total_variance", NumberOrNull(estimate.total_variance)},
         {"variance_of_mean",
          NumberOrNull(estimate.total_variance / estimate.episodes)},
         {"estimate", ShownStates(mdp, estimate.mean_s_a, mdp.num_actions())}});
    table += internal::StrFormat(
        "  %-13s %12s %12s %14s %14s\n", name.c_str(), Cell(error).c_str(),
        Cell(relative).c_str(), Cell(estimate.total_variance).c_str(),
        Cell(estimate.total_variance / estimate.episodes).c_str());
  }
  if (output.format == "json") {
    nlohmann::json json = ModelJson(model);
    json.update({{"mode", "check"},
                 {"horizon", options.horizon},
                 {"gamma", options.gamma},
                 {"episodes", options.episodes_per_step},
                 {"seed", options.seed},
                 {"baseline", baseline_name},
                 {"theta", "zero (uniform policy)"},
                 {"exact_objective", exact.objective},
                 {"exact_gradient",
                  ShownStates(mdp, exact.gradient_s_a, mdp.num_actions())},
                 {"exact_gradient_norm", exact_norm},
                 {"estimators", rows}});
    if (output.timings) json["seconds"] = stopwatch.Seconds();
    return json.dump(2) + "\n";
  }
  return internal::StrFormat(
             "%s: %d states, %d actions, horizon %d, gamma %s\n"
             "uniform policy (theta = 0): exact J %.6f, |exact gradient| "
             "%.6g\n"
             "%d episodes, the same for every estimator; baseline of eq. 10: "
             "%s\n\n",
             model.name.c_str(), mdp.num_shown_states(), mdp.num_actions(),
             options.horizon, internal::FormatNumber(options.gamma).c_str(),
             exact.objective, exact_norm, options.episodes_per_step,
             baseline_name.c_str()) +
         table +
         "\ntotal var: sum over (s, a) of the sample variance of one "
         "episode's estimate;\nvar of mean: that / episodes, the expected "
         "|g - grad|^2.\n";
}

}  // namespace

int RunPg(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  PolicyGradientOptions pg;
  pg.exact_objective_every = 100;
  OutputOptions output;
  std::string estimator = GradientEstimatorName(pg.estimator);
  std::string baseline = BaselineSourceName(pg.baseline);
  std::string ascent = AscentName(pg.ascent);
  bool check = false;
  bool ascii = false;
  int check_episodes = 1000;

  po::options_description learning = OptionGroup("Policy gradient");
  learning.add_options()(
      "horizon", IntegerValue(&pg.horizon, 1)->default_value(pg.horizon),
      "H: steps per episode at most (an episode also ends in a terminal "
      "state)")("gamma",
                po::value(&pg.gamma)->default_value(
                    pg.gamma, internal::FormatNumber(pg.gamma)),
                "discount in (0, 1]; 1 is the course's undiscounted R(tau)")(
      "episodes",
      IntegerValue(&pg.episodes_per_step, 2)
          ->default_value(pg.episodes_per_step),
      "K: episodes per gradient step (at least 2)")(
      "iterations",
      IntegerValue(&pg.iterations, 0)->default_value(pg.iterations),
      "gradient steps")(
      "step-size",
      po::value(&pg.step_size)
          ->default_value(pg.step_size, internal::FormatNumber(pg.step_size)),
      "step n ascends by step-size / (1 + step-decay * n)")(
      "step-decay",
      po::value(&pg.step_decay)
          ->default_value(pg.step_decay, internal::FormatNumber(pg.step_decay)),
      "decay of the step size (0: fixed)")(
      "estimator", po::value(&estimator)->default_value(estimator),
      ("one of: " + internal::JoinNames(GradientEstimatorNames()) +
       " (eq. 3, 5 and 10 of the course)")
          .c_str())("baseline", po::value(&baseline)->default_value(baseline),
                    "baseline of eq. 10: exact (V_t of the current policy, "
                    "from the model), td (LSTD on the previous step's "
                    "episodes) or none (0)")(
      "ascent", po::value(&ascent)->default_value(ascent),
      ("one of: " + internal::JoinNames(AscentNames()) +
       " (plain: theta += step g; per-visit: rows divided by visits per "
       "episode; natural: also by pi(a|s))")
          .c_str())(
      "probability-floor",
      po::value(&pg.probability_floor)
          ->default_value(pg.probability_floor,
                          internal::FormatNumber(pg.probability_floor)),
      "natural ascent: divide by max(pi(a|s), this)")(
      "step-limit",
      po::value(&pg.step_limit)
          ->default_value(pg.step_limit, internal::FormatNumber(pg.step_limit)),
      "largest change of one parameter per step (0: none)")(
      "exact-every",
      IntegerValue(&pg.exact_objective_every, 0)
          ->default_value(pg.exact_objective_every),
      "the learning curve's exact J every this many steps (and at the last; "
      "0: never, though the learned policy's J is still computed): one "
      "evaluation of the model each, so 1 doubles the run time")(
      "seed", SeedValue(&pg.seed), "seed of the sampled episodes")(
      "check", po::bool_switch(&check),
      "instead of training: each estimator at theta = 0 against the exact "
      "gradient, on the same episodes")(
      "check-episodes",
      IntegerValue(&check_episodes, 2)->default_value(check_episodes),
      "--check: episodes to estimate from");
  OptionScopes scopes;
  scopes.Restrict({"plot"}, "draws the learning curve, which --check has not",
                  [&] { return !check; });
  scopes.Restrict(
      {"episodes", "iterations", "step-size", "step-decay", "estimator",
       "ascent", "probability-floor", "step-limit", "exact-every", "ascii"},
      "applies only to training, not with --check", [&] { return !check; });
  scopes.Restrict({"check-episodes"}, "applies only with --check",
                  [&] { return check; });
  scopes.Restrict({"baseline"},
                  "applies only with --estimator baseline or --check",
                  [&] { return check || estimator == "baseline"; });
  scopes.Restrict({"probability-floor"}, "applies only with --ascent natural",
                  [&] { return ascent == "natural"; });
  po::options_description drawing = OptionGroup("Drawing");
  std::string plot;
  AddAsciiOption(drawing, ascii, "the learned policy", output, scopes);
  AddPlotOption(drawing, plot,
                "the learning curve: the gap J* - J of the exact J to the "
                "optimum against steps, on a log axis");
  po::options_description options = OptionGroup("");
  bool quiet = false;
  options.add(ModelSourceDescription(source))
      .add(learning)
      .add(OutputDescription(output, scopes))
      .add(drawing)
      .add(ProgressDescription(quiet));

  po::variables_map variables;
  if (!ParseSubcommand(
          args, options, "Usage: bellman pg [options]",
          "Policy gradient with a softmax policy (one parameter per state and "
          "action) over\n"
          "a finite horizon: trains by gradient ascent from the uniform "
          "policy and prints\n"
          "the learning curve, the learned policy and its gap to the "
          "finite-horizon\n"
          "optimum; with --check, compares the three Monte-Carlo estimators "
          "with the exact\n"
          "gradient and shows their variances on the same episodes.",
          variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  CheckOutputFormat(output);
  pg.estimator = ParseGradientEstimator(estimator);
  pg.baseline = ParseBaselineSource(baseline);
  pg.ascent = ParseAscent(ascent);
  scopes.Check(variables);
  std::string error;
  if (!pg.IsValid(&error)) throw InvalidInput(error);
  CheckPlotFile(plot);
  if (!plot.empty() && pg.exact_objective_every == 0) {
    throw InvalidInput(
        "--plot draws the learning curve's exact J, which --exact-every 0 "
        "does not compute");
  }
  OutputFiles outputs;
  outputs.Add("--output", output.output);
  if (!plot.empty()) outputs.Add("--plot", plot);

  const LoadedModel model = LoadModel(source);
  if (check) {
    PolicyGradientOptions check_options = pg;
    check_options.episodes_per_step = check_episodes;
    outputs.Set("--output", Check(model, check_options, output));
    outputs.Write();
    return kExitOk;
  }
  const double optimum =
      ComputeFiniteHorizonOptimum(model.mdp, pg.horizon, pg.gamma).objective;
  ProgressLine progress(quiet);
  if (progress.shown()) {
    pg.on_progress = [&](int steps, double estimated_objective) {
      progress.Update("policy gradient", steps, pg.iterations, "steps",
                      "J of the last step's episodes " +
                          internal::FormatNumber(estimated_objective));
    };
  }
  PolicyGradientResult result = TrainPolicyGradient(model.mdp, pg);
  progress.Clear();
  if (!result.summary.answered()) {
    throw InvalidInput(internal::StrFormat(
        "%s %s (--step-size %s, --step-limit %s)",
        result.summary.algorithm.c_str(), result.summary.message.c_str(),
        internal::FormatNumber(pg.step_size).c_str(),
        internal::FormatNumber(pg.step_limit).c_str()));
  }
  // The gap is the command's answer, and it costs one evaluation, as the
  // optimum did: --exact-every 0 spares the curve's points, not this.
  if (std::isnan(result.exact_objective)) {
    result.exact_objective = ComputeExactPolicyGradient(
                                 model.mdp, result.policy, pg.horizon, pg.gamma)
                                 .objective;
  }
  if (!plot.empty()) {
    const LearningRun run{"the policy's exact J* − J", &result};
    const CurvePicture picture = LearningCurvePicture(
        "Policy gradient on " + model.name, {&run, 1}, optimum);
    SetPicture(outputs, "--plot", [&](PictureFormat format) {
      return DrawCurves(picture, format);
    });
  }
  outputs.Set(
      "--output",
      output.format == "json"
          ? TrainJson(model, pg, result, optimum, output.timings).dump(2) + "\n"
          : TrainText(model, pg, result, optimum, ascii));
  outputs.Write();
  return kExitOk;
}

}  // namespace bellman
