#include <algorithm>
#include <initializer_list>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bellman/algorithms/evaluation_methods.h"
#include "bellman/algorithms/learning/td.h"
#include "bellman/algorithms/learning/value_function.h"
#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/name_table.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/json_fields.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/cli/plot_option.h"
#include "bellman/tools/cli/policy_source.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/drawing/picture.h"
#include "bellman/tools/drawing/render.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/tools/process/progress.h"

namespace bellman {
namespace po = boost::program_options;
namespace {

constexpr const char* kPolicyKinds[] = {"optimal", "uniform"};

// What the command line asks for, beside the algorithms' own options.
struct EvaluateSettings {
  std::string method_name = "td";
  const EvaluationMethod* method = nullptr;  // found from method_name
  std::string features = "tabular";
  std::string policy_file;
  std::string policy_kind = "optimal";
  bool expected = false;
  int threads = 0;  // of the exact check's sweeps
};

// One run's answer and how it was reached.
struct Evaluation {
  std::string policy_source;
  // The evaluated policy's action per state, when it has one (not uniform,
  // not a file that spreads a state's probability over several actions).
  DeterministicPolicy deterministic_policy;
  FeatureSpec features;
  TdResult result;
  PredictionAssessment assessment;
};

StochasticPolicy ChooseEvaluatedPolicy(const EvaluateSettings& settings,
                                       const Mdp& mdp, double gamma,
                                       Evaluation& evaluation) {
  if (settings.policy_kind == "uniform") {
    evaluation.policy_source = "uniform random policy";
    return UniformOverAvailableActions(mdp);
  }
  ChosenPolicy chosen = ChoosePolicy(settings.policy_file, mdp, gamma);
  evaluation.policy_source = chosen.source;
  evaluation.deterministic_policy = std::move(chosen.policy.actions);
  return std::move(chosen.policy.probabilities);
}

// --method's help: each method and what it does.
std::string MethodHelp() {
  std::string help;
  for (const EvaluationMethod& method : EvaluationMethods()) {
    if (!help.empty()) help += ", ";
    help += std::string(method.name) + " (" + method.description + ")";
  }
  return help;
}

// The names of the methods for which `selected` holds, "a, b or c".
std::string MethodNamesWhere(bool (*selected)(const EvaluationMethod&)) {
  std::vector<std::string> names;
  for (const EvaluationMethod& method : EvaluationMethods()) {
    if (selected(method)) names.push_back(method.name);
  }
  return JoinNamesWithOr(names);
}

// Shows online TD's samples and fitted TD's outer steps on `progress`, which
// must outlive the runs.
void ShowProgress(ProgressLine& progress, OnlineTdOptions& online,
                  FittedTdOptions& fitted) {
  if (!progress.shown()) return;
  online.on_progress = [&progress, total = online.samples](int64_t samples) {
    progress.Update("online TD", static_cast<double>(samples),
                    static_cast<double>(total), "samples", "");
  };
  fitted.on_progress = [&progress, tolerance = fitted.tolerance,
                        estimate = GeometricEstimate(fitted.tolerance)](
                           int steps, double residual) mutable {
    progress.UpdateTowardEstimate(
        "fitted TD", steps, estimate.TotalIterations(steps, residual),
        "outer steps",
        internal::StrFormat("projected Bellman residual %.3g (tolerance %s)",
                            residual,
                            internal::FormatNumber(tolerance).c_str()));
  };
}

Evaluation Evaluate(const Mdp& mdp, const EvaluateSettings& settings,
                    OnlineTdOptions online, FittedTdOptions fitted,
                    const LstdOptions& lstd, ProgressLine& progress) {
  Evaluation evaluation;
  progress.Show("choosing the policy...");
  const StochasticPolicy pi =
      ChooseEvaluatedPolicy(settings, mdp, online.gamma, evaluation);
  evaluation.features = ParseFeatureSpec(settings.features);
  ShowProgress(progress, online, fitted);
  EvaluationInputs inputs;
  inputs.features = evaluation.features;
  inputs.expected = settings.expected;
  inputs.online = online;
  inputs.fitted = fitted;
  inputs.lstd = lstd;
  inputs.on_stage = [&progress](const std::string& stage) {
    progress.Show(stage);
  };
  TdResult& result = evaluation.result;
  result = RunEvaluation(*settings.method, mdp, pi, inputs);
  if (result.summary.termination == Termination::kFailed) {
    throw InvalidInput(result.summary.message);
  }
  // Divergence is no answer, and prints nothing but this line.
  if (!result.summary.answered()) {
    throw InvalidInput(
        result.summary.algorithm + " " + result.summary.message +
        (settings.method_name == "td"
             ? " (--step-size " + internal::FormatNumber(online.step_size) + ")"
             : std::string()));
  }
  progress.Show("comparing with the exact V^pi...");
  evaluation.assessment =
      AssessPrediction(mdp, pi, result.values, result.state_weights,
                       online.gamma, settings.threads);
  return evaluation;
}

// Where state_weights come from: exact V^pi is judged under the uniform nu
// whatever --nu says, and --expected uses the uniform nu too.
std::string NuName(const EvaluateSettings& settings,
                   const OnlineTdOptions& online) {
  if (!settings.method->draws_samples) return "uniform";
  if (!DrawsSamples(*settings.method, settings.expected)) {
    return "expected-uniform";
  }
  return StateDistributionName(online.state_distribution);
}

std::string EvaluateJson(const LoadedModel& model,
                         const EvaluateSettings& settings,
                         const OnlineTdOptions& online,
                         const FittedTdOptions& fitted,
                         const Evaluation& evaluation, bool timings) {
  const TdResult& result = evaluation.result;
  const PredictionAssessment& assessment = evaluation.assessment;
  const Summary& summary = result.summary;
  nlohmann::json json = ModelJson(model);
  json.update({
      {"method", settings.method_name},
      {"features", !settings.method->uses_features
                       ? std::string("exact")
                       : evaluation.features.ToString()},
      {"gamma", online.gamma},
      {"policy_source", evaluation.policy_source},
      {"nu", NuName(settings, online)},
      {"samples", result.samples},
      {"seed", online.seed},
      {"algorithm", summary.algorithm},
      {"termination", TerminationName(summary.termination)},
      {"converged", summary.converged()},
      {"message", summary.message},
      {"iterations", summary.iterations},
      {"num_parameters", result.parameters.size()},
      {"values", ShownStates(model.mdp, result.values)},
      {"exact_values", ShownStates(model.mdp, assessment.exact_values)},
      {"errors",
       {{"sup", NumberOrNull(assessment.sup_error)},
        {"nu_weighted", NumberOrNull(assessment.nu_weighted_error)}}},
      {"bellman_error", NumberOrNull(assessment.bellman_error)},
      {"bound", NumberOrNull(assessment.bound)},
      // null where the bound exceeds a double: neither held nor violated.
      {"bound_holds", assessment.bound_checked
                          ? nlohmann::json(assessment.bound_holds)
                          : nlohmann::json(nullptr)},
      {"state_weights", ShownStates(model.mdp, result.state_weights)},
  });
  if (settings.method_name == "td") {
    json.update({{"batch_size", online.batch_size},
                 {"step_size", online.step_size},
                 {"step_schedule", StepScheduleName(online.schedule)},
                 {"step_decay_updates", online.decay_updates}});
  }
  if (settings.method_name == "fitted-td") {
    json.update({{"loss", RegressionLossName(fitted.loss)},
                 {"loss_scale", fitted.loss_scale},
                 {"tolerance", fitted.tolerance},
                 {"projected_residual_history", result.residual_history},
                 {"ceres_iterations", result.inner_iterations}});
  }
  if (timings) {
    json["seconds"] = summary.seconds;
    json["build_seconds"] = model.build_seconds;
  }
  return json.dump(2) + "\n";
}

// Two drawings side by side, line by line.
std::string SideBySide(const std::string& left, const std::string& right) {
  std::istringstream left_lines(left), right_lines(right);
  std::string a, b, out;
  size_t width = 0;
  for (std::istringstream probe(left); std::getline(probe, a);) {
    width = std::max(width, a.size());
  }
  while (true) {
    const bool more_left = static_cast<bool>(std::getline(left_lines, a));
    const bool more_right = static_cast<bool>(std::getline(right_lines, b));
    if (!more_left && !more_right) break;
    if (!more_left) a.clear();
    if (!more_right) b.clear();
    out += a + std::string(width - a.size() + 4, ' ') + b + "\n";
  }
  return out;
}

std::string EvaluateText(const LoadedModel& model,
                         const EvaluateSettings& settings,
                         const OnlineTdOptions& online,
                         const Evaluation& evaluation) {
  const Mdp& mdp = model.mdp;
  const TdResult& result = evaluation.result;
  const PredictionAssessment& assessment = evaluation.assessment;
  std::string text = internal::StrFormat(
      "%s: %d states, %d actions, gamma %s\nPolicy: %s\nMethod: %s",
      model.name.c_str(), mdp.num_shown_states(), mdp.num_actions(),
      internal::FormatNumber(online.gamma).c_str(),
      evaluation.policy_source.c_str(), settings.method_name.c_str());
  if (settings.method->uses_features) {
    text += internal::StrFormat(", features %s (%zu parameters), ",
                                evaluation.features.ToString().c_str(),
                                result.parameters.size());
    text += result.samples > 0
                ? internal::Counted(result.samples, "sample")
                : std::string("the model's expected transitions");
  }
  text += "\n\n";
  if (mdp.grid() && mdp.grid()->cols <= kMaxDrawnColumns) {
    text += SideBySide("f(s)\n" + RenderValueGrid(*mdp.grid(), result.values),
                       "V^pi(s)\n" + RenderValueGrid(*mdp.grid(),
                                                     assessment.exact_values)) +
            "\n";
  } else if (mdp.grid()) {
    text += TooWideToDrawNote(*mdp.grid(), "every value");
  } else {
    text += "state            f(s)       V^pi(s)\n";
    const char* format =
        NeedsExponents(result.values) || NeedsExponents(assessment.exact_values)
            ? "%-12s %10.3e %10.3e\n"
            : "%-12s %10.4f %10.4f\n";
    for (int s = 0; s < mdp.num_shown_states(); ++s) {
      text += internal::StrFormat(format, mdp.state_name(s).c_str(),
                                  result.values[s], assessment.exact_values[s]);
    }
    text += "\n";
  }
  text += internal::StrFormat(
      "Prediction error: sup %.4g, nu-weighted %.4g\n"
      "Largest Bellman error c = %.4g; ",
      assessment.sup_error, assessment.nu_weighted_error,
      assessment.bellman_error);
  text += assessment.bound_checked
              ? internal::StrFormat(
                    "bound c/(1-gamma) = %.4g: %s\n", assessment.bound,
                    assessment.bound_holds ? "holds" : "VIOLATED")
              : std::string(
                    "bound c/(1-gamma) exceeds a double: nothing to "
                    "check\n");
  text += result.summary.algorithm + ": " + result.summary.message + "\n";
  return text;
}

}  // namespace

int RunEvaluate(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  OutputOptions output;
  bool quiet = false;
  EvaluateSettings settings;
  OnlineTdOptions online;
  FittedTdOptions fitted;
  LstdOptions lstd;
  std::string nu = StateDistributionName(online.state_distribution);
  std::string schedule = StepScheduleName(online.schedule);
  std::string loss = RegressionLossName(fitted.loss);

  po::options_description what = OptionGroup("What to evaluate");
  what.add_options()(
      "method",
      po::value(&settings.method_name)->default_value(settings.method_name),
      MethodHelp().c_str())(
      "features",
      po::value(&settings.features)->default_value(settings.features),
      "f(s; theta): tabular, poly:D (monomials of the grid row and column up "
      "to degree D), rbf:K[:W] (K x K Gaussian bumps of width W, default the "
      "spacing), file:PATH (S rows of d numbers), nn:H (H tanh units)")(
      "gamma",
      po::value(&online.gamma)
          ->default_value(online.gamma, internal::FormatNumber(online.gamma)),
      (std::string("discount factor in [0, 1)") + kFileDiscountHelp).c_str())(
      "policy", po::value(&settings.policy_file)->value_name("FILE"),
      "the policy to evaluate: per state an action (index or name) or a row "
      "of probabilities, as JSON (`bellman solve` or `bellman pg --format "
      "json` output) or text; default the optimal policy by value "
      "iteration")(
      "policy-kind",
      po::value(&settings.policy_kind)->default_value(settings.policy_kind),
      "without --policy: optimal, or uniform (each available action of a "
      "state equally likely)");
  po::options_description sampling = OptionGroup(
      "Samples (--method td, or fitted-td and lstd without --expected)");
  sampling.add_options()(
      "samples",
      IntegerValue<int64_t>(&online.samples, 1, kMaxSamples)
          ->default_value(online.samples),
      "N: transitions (td: consumed in N / batch updates; fitted-td, lstd: "
      "the buffer)")(
      "seed", SeedValue(&online.seed),
      "seed of the samples (and of a network's initial weights)")(
      "nu", po::value(&nu)->default_value(nu),
      "where states come from: uniform (over non-terminal states), on-policy "
      "(running pi from rho), replay (a buffer filled by running pi, sampled "
      "uniformly; for fitted-td and lstd the same as on-policy)")(
      "horizon",
      IntegerValue(&online.horizon, 1)->default_value(online.horizon),
      "on-policy, replay: steps before an episode restarts from rho")(
      "buffer-size",
      IntegerValue<int64_t>(&online.buffer_size, 0, kMaxSamples)
          ->default_value(online.buffer_size),
      "td with replay: transitions in the buffer (0: N)")(
      "expected", po::bool_switch(&settings.expected),
      "fitted-td, lstd: the model's expected transitions under the uniform nu "
      "instead of samples (model-based)");
  po::options_description td = OptionGroup("Online TD (--method td)");
  td.add_options()(
      "batch",
      IntegerValue(&online.batch_size, 1)->default_value(online.batch_size),
      "B: transitions per semi-gradient step")(
      "step-size",
      po::value(&online.step_size)
          ->default_value(online.step_size,
                          internal::FormatNumber(online.step_size)),
      "mu_0 > 0")("step-schedule",
                  po::value(&schedule)->default_value(schedule),
                  "constant (mu_n = mu_0) or decaying (mu_n = mu_0 / (1 + n / "
                  "n_0), Robbins-Monro)")(
      "step-decay",
      po::value(&online.decay_updates)
          ->default_value(online.decay_updates,
                          internal::FormatNumber(online.decay_updates)),
      "n_0 of the decaying schedule, in updates");
  po::options_description batch = OptionGroup("Fitted TD (--method fitted-td)");
  batch.add_options()("loss", po::value(&loss)->default_value(loss),
                      ("rho of the regression, one of: " +
                       internal::JoinNames(RegressionLossNames()))
                          .c_str())(
      "loss-scale",
      po::value(&fitted.loss_scale)
          ->default_value(fitted.loss_scale,
                          internal::FormatNumber(fitted.loss_scale)),
      "delta of huber and soft-l1")(
      "tolerance",
      po::value(&fitted.tolerance)
          ->default_value(fitted.tolerance,
                          internal::FormatNumber(fitted.tolerance)),
      "stop when the projected Bellman residual is below this")(
      "max-outer-iterations",
      IntegerValue(&fitted.max_outer_iterations, 1)
          ->default_value(fitted.max_outer_iterations),
      "outer steps (Ceres solves) at most");
  po::options_description lstd_group = OptionGroup("LSTD (--method lstd)");
  lstd_group.add_options()(
      "ridge",
      po::value(&lstd.ridge)
          ->default_value(lstd.ridge, internal::FormatNumber(lstd.ridge)),
      "solve (A + ridge I) theta = b");
  OptionScopes scopes;
  po::options_description options = OptionGroup("");
  options.add(ModelSourceDescription(source))
      .add(what)
      .add(sampling)
      .add(td)
      .add(batch)
      .add(lstd_group)
      .add(ThreadsDescription(settings.threads))
      .add(OutputDescription(output, scopes));
  std::string plot;
  po::options_description drawing = OptionGroup("Drawing");
  AddPlotOption(drawing, plot,
                "the learned f(s) on the grid with the evaluated policy's "
                "arrows (grid worlds only)");
  options.add(drawing).add(ProgressDescription(quiet));
  const auto method_is = [&](std::string_view name) {
    return settings.method_name == name;
  };
  const auto sampled = [&] {
    return DrawsSamples(*settings.method, settings.expected);
  };
  scopes.Restrict({"features"},
                  "applies only with --method " +
                      MethodNamesWhere([](const EvaluationMethod& m) {
                        return m.uses_features;
                      }),
                  [&] { return settings.method->uses_features; });
  scopes.Restrict({"policy-kind"}, "applies only without --policy",
                  [&] { return settings.policy_file.empty(); });
  scopes.Restrict({"expected"},
                  "applies only with --method " +
                      MethodNamesWhere([](const EvaluationMethod& m) {
                        return m.takes_expected;
                      }),
                  [&] { return settings.method->takes_expected; });
  scopes.Restrict({"seed"},
                  "applies only where samples are drawn (--method td, or "
                  "fitted-td and lstd without --expected) or a network is "
                  "initialised (nn features)",
                  [&] {
                    return sampled() ||
                           (settings.method->uses_features &&
                            !ParseFeatureSpec(settings.features).linear());
                  });
  scopes.Restrict({"samples", "nu"},
                  "applies only where samples are drawn (--method td, or "
                  "fitted-td and lstd without --expected)",
                  sampled);
  scopes.Restrict({"horizon"},
                  "applies only where samples come from episodes (--nu "
                  "on-policy or replay)",
                  [&] { return sampled() && nu != "uniform"; });
  scopes.Restrict({"buffer-size"},
                  "applies only with --method td and --nu replay",
                  [&] { return method_is("td") && nu == "replay"; });
  scopes.RestrictGroup(td, "applies only with --method td",
                       [&] { return method_is("td"); });
  scopes.Restrict({"step-decay"}, "applies only with --step-schedule decaying",
                  [&] { return schedule == "decaying"; });
  scopes.RestrictGroup(batch, "applies only with --method fitted-td",
                       [&] { return method_is("fitted-td"); });
  scopes.Restrict({"loss-scale"}, "applies only with --loss huber or soft-l1",
                  [&] { return loss == "huber" || loss == "soft-l1"; });
  scopes.RestrictGroup(lstd_group, "applies only with --method lstd",
                       [&] { return method_is("lstd"); });

  po::variables_map variables;
  if (!ParseSubcommand(
          args, options, "Usage: bellman evaluate [options]",
          "Policy evaluation from samples: learns f(s; theta) ~ V^pi by "
          "temporal differences\n"
          "(online TD(0), fitted TD with Ceres, or LSTD) with tabular, linear "
          "or neural\n"
          "features, and judges it against the exact V^pi: the prediction "
          "error (sup and\n"
          "nu-weighted), the largest Bellman error c, and the course's bound "
          "|f - V^pi| <= c/(1-gamma).\n"
          "Exit code 3 if fitted TD stopped before its tolerance.",
          variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  CheckOutputFormat(output);
  settings.method = &FindEvaluationMethod(settings.method_name);
  if (std::find(std::begin(kPolicyKinds), std::end(kPolicyKinds),
                settings.policy_kind) == std::end(kPolicyKinds)) {
    throw InvalidInput(
        UnknownNameMessage("policy kind", settings.policy_kind,
                           {std::begin(kPolicyKinds), std::end(kPolicyKinds)}));
  }
  if (settings.policy_kind == "uniform" && !settings.policy_file.empty()) {
    throw InvalidInput(
        "choose --policy FILE or --policy-kind uniform, not both");
  }
  online.state_distribution = ParseStateDistribution(nu);
  online.schedule = ParseStepSchedule(schedule);
  fitted.loss = ParseRegressionLoss(loss);
  scopes.Check(variables);
  fitted.gamma = lstd.gamma = online.gamma;
  fitted.seed = online.seed;
  // Exact evaluation reads none of the learners' options, and takes gamma = 1
  // where every policy terminates (its own check says so).
  // The learned methods' settings, before any work and again once the
  // model's file has given its discount.
  const auto check_learned_settings = [&] {
    if (!settings.method->uses_features) return;
    if (!(online.gamma >= 0.0 && online.gamma < 1.0)) {
      throw InvalidInput("gamma must be in [0, 1) for --method " +
                         settings.method_name + ", got " +
                         internal::FormatNumber(online.gamma));
    }
    std::string error;
    if (!online.IsValid(&error) || !fitted.IsValid(&error) ||
        !lstd.IsValid(&error)) {
      throw InvalidInput(error);
    }
  };
  check_learned_settings();
  // Bad specs fail before any work (sampling 10^6 transitions included).
  if (!ParseFeatureSpec(settings.features).linear() &&
      settings.method->linear_features) {
    throw InvalidInput("--method " + settings.method_name +
                       " needs linear features, not '" + settings.features +
                       "'");
  }

  CheckPlotFile(plot);
  OutputFiles outputs;
  outputs.Add("--output", output.output);
  if (!plot.empty()) outputs.Add("--plot", plot);

  ProgressLine progress(quiet);
  progress.Show("building the model...");
  const LoadedModel model = LoadModel(source);
  fitted.gamma = lstd.gamma = online.gamma =
      DiscountFor(variables, model, online.gamma);
  check_learned_settings();
  CheckGridPlot(plot, model);
  const Evaluation evaluation =
      Evaluate(model.mdp, settings, online, fitted, lstd, progress);
  progress.Clear();
  if (!plot.empty()) {
    GridPicture picture;
    picture.title = "f(s) by " + settings.method_name + " (" +
                    evaluation.features.ToString() + ")";
    picture.value_label = "f(s)";
    picture.values = evaluation.result.values;
    if (!evaluation.deterministic_policy.empty()) {
      picture.policy = &evaluation.deterministic_policy;
    }
    SetPicture(outputs, "--plot", [&](PictureFormat format) {
      return DrawGridPicture(model.mdp, picture, format);
    });
  }
  outputs.Set("--output",
              output.format == "json"
                  ? EvaluateJson(model, settings, online, fitted, evaluation,
                                 output.timings)
                  : EvaluateText(model, settings, online, evaluation));
  outputs.Write();
  const Summary& summary = evaluation.result.summary;
  if (summary.termination == Termination::kIterationLimit) {
    std::cerr << "bellman: warning: " << summary.algorithm << " "
              << summary.message << "\n";
    return kExitNotConverged;
  }
  return kExitOk;
}

}  // namespace bellman
