#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "bellman/algorithms/planners.h"
#include "bellman/algorithms/planning/planning.h"
#include "bellman/algorithms/planning/q_values.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/json_fields.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/cli/plot_option.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/commands/lp_commands.h"
#include "bellman/tools/drawing/picture.h"
#include "bellman/tools/drawing/render.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/tools/process/progress.h"

namespace bellman {
namespace po = boost::program_options;
namespace {

// The fields that describe the model and the run, without the solution arrays;
// the wall-clock ones only when `timings`.
nlohmann::json SolveJsonHeader(const LoadedModel& model, const Planner& planner,
                               const PlanningOptions& options,
                               const Summary& summary, bool timings) {
  nlohmann::json json = ModelJson(model);
  json.update({
      {"gamma", options.gamma},
      {"algorithm", summary.algorithm},
      // null where the run did not read the setting: --epsilon replaces the
      // tolerance, and the LP has its own limit.
      {"tolerance",
       planner.tolerance_meaning != nullptr && options.epsilon == 0.0
           ? nlohmann::json(options.tolerance)
           : nlohmann::json()},
      {"max_iterations", planner.uses_max_iterations
                             ? nlohmann::json(options.max_iterations)
                             : nlohmann::json()},
      {"iterations", summary.iterations},
      {"converged", summary.converged()},
      {"termination", TerminationName(summary.termination)},
      {"message", summary.message},
      {"last_change", NumberOrNull(summary.last_change)},
      {"change_history", summary.change_history},
      {"residual", NumberOrNull(summary.bellman_residual)},
      {"bound", NumberOrNull(summary.value_error_bound)},
      {"policy_loss_bound", NumberOrNull(summary.policy_loss_bound)},
  });
  if (timings) {
    json["seconds"] = summary.seconds;
    json["build_seconds"] = model.build_seconds;
  }
  if (planner.uses_evaluation_sweeps) {
    json["evaluation_sweeps"] = options.evaluation_sweeps;
  }
  if (options.epsilon > 0.0) json["epsilon"] = options.epsilon;
  return json;
}

// Q(s, .) of the shown states, one array per state.
std::vector<std::vector<double>> QValueRows(const Mdp& mdp,
                                            std::span<const double> q_s_a) {
  const int A = mdp.num_actions();
  std::vector<std::vector<double>> rows(mdp.num_shown_states());
  for (size_t s = 0; s < rows.size(); ++s) {
    rows[s].assign(q_s_a.begin() + s * A, q_s_a.begin() + (s + 1) * A);
  }
  return rows;
}

// What the other criteria return beyond values and policy, in place of the
// discounted criterion's fields that mean nothing for them.
void AddCriterionJson(const Mdp& mdp, const Planner& planner,
                      const PlanningOptions& options,
                      const PlanningResult& result, nlohmann::json& json) {
  switch (planner.criterion) {
    case PlanningCriterion::kDiscounted:
      return;
    case PlanningCriterion::kFiniteHorizon: {
      for (const char* field :
           {"tolerance", "max_iterations", "last_change", "change_history",
            "residual", "bound", "policy_loss_bound"}) {
        json.erase(field);
      }
      json["horizon"] = options.horizon;
      std::vector<std::vector<double>> stage_values;
      for (const std::vector<double>& v : result.stage_values) {
        stage_values.push_back(ShownStates(mdp, v));
      }
      std::vector<DeterministicPolicy> stage_policies;
      for (const DeterministicPolicy& policy : result.stage_policies) {
        stage_policies.push_back(ShownStates(mdp, policy));
      }
      json["stage_values"] = std::move(stage_values);
      json["stage_policies"] = std::move(stage_policies);
      return;
    }
    case PlanningCriterion::kAverageReward:
      for (const char* field :
           {"gamma", "residual", "bound", "policy_loss_bound"}) {
        json.erase(field);
      }
      json["aperiodicity"] = options.aperiodicity;
      json["average_reward"] =
          NumberOrNull(0.5 * (result.gain_lower + result.gain_upper));
      json["average_reward_interval"] = {NumberOrNull(result.gain_lower),
                                         NumberOrNull(result.gain_upper)};
      return;
  }
}

// Consumes the model: on a large lake the JSON text is a third the size of the
// model, so the model is released before the text is made, and the peak memory
// is the solve.
std::string SolveJson(LoadedModel&& model, const Planner& planner,
                      const PlanningOptions& options,
                      const PlanningResult& result,
                      std::span<const double> q_values,
                      const nlohmann::json& lp_fields, bool timings) {
  nlohmann::json json =
      SolveJsonHeader(model, planner, options, result.summary, timings);
  json.update(lp_fields);
  AddCriterionJson(model.mdp, planner, options, result, json);
  if (!q_values.empty()) {
    json["q_values"] = QValueRows(model.mdp, q_values);
    json["action_gaps"] = ShownStates(
        model.mdp, ActionGaps(model.mdp, q_values, options.tie_tolerance));
  }
  json["policy"] = ShownStates(model.mdp, result.policy);
  std::vector<double> values = ShownStates(model.mdp, result.values);
  { const Mdp released = std::move(model.mdp); }
  json[planner.criterion == PlanningCriterion::kAverageReward ? "bias"
                                                              : "values"] =
      std::move(values);
  return json.dump(2) + "\n";
}

// A table of Q(s, a), one line per shown state, with the action gap that
// tells a tie (gap 0) from a clear choice.
std::string RenderQValueTable(const Mdp& mdp, std::span<const double> q_s_a,
                              double tie_tolerance) {
  const int A = mdp.num_actions();
  const std::vector<double> gaps = ActionGaps(mdp, q_s_a, tie_tolerance);
  const bool exponents = NeedsExponents(q_s_a);
  // Each number with the space before it, one column.
  auto number = [exponents](double x) {
    return internal::StrFormat(exponents ? " %12.4e" : " %12.4f", x);
  };
  std::string text = internal::StrFormat("%-12s", "state");
  for (int a = 0; a < A; ++a) {
    text += internal::StrFormat(" %12.12s", mdp.action_name(a).c_str());
  }
  text += internal::StrFormat(" %12s\n", "gap");
  for (int s = 0; s < mdp.num_shown_states(); ++s) {
    text += internal::StrFormat("%-12.12s", mdp.state_name(s).c_str());
    for (int a = 0; a < A; ++a) {
      text += number(q_s_a[static_cast<size_t>(s) * A + a]);
    }
    text += number(gaps[s]) + "\n";
  }
  return text;
}

std::string SolveText(const LoadedModel& model, const Planner& planner,
                      const PlanningOptions& options,
                      const PlanningResult& result,
                      std::span<const double> q_values, bool ascii) {
  const Mdp& mdp = model.mdp;
  const std::string criterion =
      planner.criterion == PlanningCriterion::kAverageReward
          ? "average reward"
          : "gamma " + internal::FormatNumber(options.gamma) +
                (planner.criterion == PlanningCriterion::kFiniteHorizon
                     ? internal::StrFormat(", horizon %d", options.horizon)
                     : "");
  std::string text = internal::StrFormat(
      "%s: %d states, %d actions, %s, %s\n\n", model.name.c_str(),
      mdp.num_shown_states(), mdp.num_actions(), criterion.c_str(),
      result.summary.algorithm.c_str());
  if (planner.criterion == PlanningCriterion::kAverageReward) {
    text += internal::StrFormat(
        "Average reward %.6g, certified in [%.6g, %.6g]\n\n",
        0.5 * (result.gain_lower + result.gain_upper), result.gain_lower,
        result.gain_upper);
  }
  const std::string values_title =
      planner.criterion == PlanningCriterion::kAverageReward ? "Bias"
      : planner.criterion == PlanningCriterion::kFiniteHorizon
          ? internal::StrFormat(
                "Values and policy with %d steps to go "
                "(--format json gives every stage)",
                options.horizon)
          : "Values";
  if (mdp.grid() && mdp.grid()->cols <= kMaxDrawnColumns) {
    text += values_title + "\n" + RenderValueGrid(*mdp.grid(), result.values) +
            "\n";
    text += "Policy (" + PolicyGridKey(*mdp.grid()) + ")\n" +
            RenderPolicyGrid(mdp, result.policy, ascii) + "\n";
  } else if (mdp.grid()) {
    text += TooWideToDrawNote(*mdp.grid(), "every value");
  } else {
    // The table's column says "value": the other criteria say what it holds.
    if (planner.criterion != PlanningCriterion::kDiscounted) {
      text += values_title + "\n";
    }
    text += RenderValueTable(mdp, result.values, result.policy) + "\n";
  }
  if (!q_values.empty()) {
    text += mdp.grid() && mdp.grid()->cols > kMaxDrawnColumns
                ? TooWideToDrawNote(*mdp.grid(), "every Q-value")
                : "Q-values\n" +
                      RenderQValueTable(mdp, q_values, options.tie_tolerance) +
                      "\n";
  }
  text += result.summary.BriefReport() +
          internal::StrFormat("; model built in %.3g s\n", model.build_seconds);
  return text;
}

// Shows each iteration on `progress`: planners that stop on the tolerance
// converge geometrically, so toward the count that predicts; the others (policy
// iteration's few slow steps) by count alone.
void ShowIterations(ProgressLine& progress, const Planner& planner,
                    PlanningOptions& planning) {
  if (!progress.shown()) return;
  const std::string name = planner.name;
  const std::string unit = planner.iteration_unit;
  // --epsilon stops near a change of epsilon (1 - gamma) (planning.h).
  const bool by_epsilon = planning.epsilon > 0.0;
  const double tolerance = by_epsilon
                               ? planning.epsilon * (1.0 - planning.gamma)
                               : planning.tolerance;
  const char* target = by_epsilon ? "target" : "tolerance";
  const bool estimated = planner.tolerance_meaning != nullptr;
  planning.on_iteration = [&progress, name, unit, tolerance, target, estimated,
                           estimate = GeometricEstimate(tolerance)](
                              int iteration, double change) mutable {
    const std::string detail =
        std::isnan(change) ? std::string()
        : estimated
            ? internal::StrFormat("change %.3g (%s %s)", change, target,
                                  internal::FormatNumber(tolerance).c_str())
            : internal::StrFormat("change %.3g", change);
    if (estimated) {
      progress.UpdateTowardEstimate(name, iteration,
                                    estimate.TotalIterations(iteration, change),
                                    unit, detail);
    } else {
      progress.Update(name, iteration, 0.0, unit, detail);
    }
  };
}

bool IsDiscounted(const Planner& planner) {
  return planner.criterion == PlanningCriterion::kDiscounted;
}
bool IsFiniteHorizon(const Planner& planner) {
  return planner.criterion == PlanningCriterion::kFiniteHorizon;
}
bool IsAverageReward(const Planner& planner) {
  return planner.criterion == PlanningCriterion::kAverageReward;
}

// Finite horizon draws a picture per stage, of at most this many stages
// spread evenly from the first to the last decision, so that a long horizon
// gives a handful of files rather than thousands.
constexpr int kMaxStagePictures = 8;

// One stage's picture: stage 0 goes to the --plot file itself, stage t to the
// same name with "-t<t>" before the extension (values.png, values-t3.png).
struct StagePicture {
  int stage = 0;
  std::string option;  // its name among the outputs
  std::string path;
};

std::vector<StagePicture> StagePictures(const std::string& plot, int horizon) {
  const size_t dot = plot.find_last_of('.');
  std::vector<StagePicture> pictures;
  const int count = std::min(horizon, kMaxStagePictures);
  for (int i = 0; i < count; ++i) {
    const int stage =
        count == 1
            ? 0
            : static_cast<int>((static_cast<int64_t>(i) * (horizon - 1)) /
                               (count - 1));
    if (stage == 0) {
      pictures.push_back({0, "--plot", plot});
      continue;
    }
    const std::string suffix = internal::StrFormat("-t%d", stage);
    pictures.push_back({stage, "--plot (stage " + std::to_string(stage) + ")",
                        plot.substr(0, dot) + suffix + plot.substr(dot)});
  }
  return pictures;
}

// --epsilon's help: what it does for each planner, from the registry.
std::string EpsilonHelp() {
  return "stop as soon as |V - V*| <= E is certified for the values returned "
         "(" +
         PlannerNamesWhere([](const Planner& p) {
           return IsDiscounted(p) && !p.epsilon_checks_answer_only;
         }) +
         "); refuse an answer certified only above E (" +
         PlannerNamesWhere(
             [](const Planner& p) { return p.epsilon_checks_answer_only; }) +
         "); replaces --tolerance; needs gamma < 1; 0: off";
}

// --help's list of the algorithms, one a line.
std::string AlgorithmList() {
  std::string list;
  for (const Planner& planner : Planners()) {
    list +=
        internal::StrFormat("  %-26s %s\n", planner.name, planner.description);
  }
  return list;
}

// --tolerance's help: what it bounds for each planner that stops on it.
std::string ToleranceHelp() {
  std::string help = "stop when this bounds the";
  bool first = true;
  for (const Planner& planner : Planners()) {
    if (planner.tolerance_meaning == nullptr) continue;
    help += internal::StrFormat("%s %s (%s)", first ? "" : ";",
                                planner.tolerance_meaning, planner.name);
    first = false;
  }
  return help;
}

}  // namespace

int RunSolve(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  PlanningOptions planning;
  OutputOptions output;
  LpCommandOptions lp;
  std::string algorithm = Planners().front().name;
  bool ascii = false;
  bool quiet = false;
  bool q_values = false;
  std::string plot;

  po::options_description solver = OptionGroup("Planning");
  solver.add_options()(
      "algorithm", po::value(&algorithm)->default_value(algorithm),
      ("one of: " + internal::JoinNames(PlannerNames())).c_str())(
      "gamma",
      po::value(&planning.gamma)
          ->default_value(planning.gamma,
                          internal::FormatNumber(planning.gamma)),
      "discount factor in [0, 1); 1 only if every policy reaches a terminal "
      "state (finite-horizon: any in [0, 1])")(
      "tolerance",
      po::value(&planning.tolerance)
          ->default_value(planning.tolerance,
                          internal::FormatNumber(planning.tolerance)),
      ToleranceHelp().c_str())(
      "max-iterations",
      IntegerValue(&planning.max_iterations, 1)
          ->default_value(planning.max_iterations),
      "iterations at most (sweeps or improvement steps, as the algorithm "
      "counts them)")(
      "evaluation-sweeps",
      IntegerValue(&planning.evaluation_sweeps, 1)
          ->default_value(planning.evaluation_sweeps),
      "modified policy iteration: sweeps of T_pi per improvement step")(
      "horizon", IntegerValue(&planning.horizon, 1),
      "finite-horizon: the number of decisions H (required)")(
      "aperiodicity",
      po::value(&planning.aperiodicity)
          ->default_value(planning.aperiodicity,
                          internal::FormatNumber(planning.aperiodicity)),
      "relative-value-iteration: tau in (0, 1] of P_tau = tau P + (1 - tau) "
      "I (1: no transform)")(
      "q-values", po::bool_switch(&q_values),
      "also Q(s, a) of the returned values and each state's action gap (best "
      "minus second best Q; 0 on a tie)")(
      "epsilon",
      po::value(&planning.epsilon)
          ->default_value(planning.epsilon,
                          internal::FormatNumber(planning.epsilon)),
      EpsilonHelp().c_str());
  OptionScopes scopes;
  const Planner* planner = nullptr;
  scopes.Restrict({"evaluation-sweeps"},
                  "applies only with --algorithm " +
                      PlannerNamesWhere([](const Planner& p) {
                        return p.uses_evaluation_sweeps;
                      }),
                  [&] { return planner->uses_evaluation_sweeps; });
  scopes.Restrict({"tolerance"},
                  "applies only with --algorithm " +
                      PlannerNamesWhere([](const Planner& p) {
                        return p.tolerance_meaning != nullptr;
                      }),
                  [&] { return planner->tolerance_meaning != nullptr; });
  scopes.Restrict({"tolerance"},
                  "does not apply with --epsilon, which replaces it",
                  [&] { return planning.epsilon == 0.0; });
  // The LP planner's own limit takes the place of --max-iterations, and the
  // horizon that of finite-horizon's.
  scopes.Restrict({"max-iterations"},
                  "does not apply to --algorithm " +
                      PlannerNamesWhere([](const Planner& p) {
                        return !p.uses_max_iterations && p.needs_lp_solver;
                      }) +
                      " (--lp-iteration-limit limits the LP)",
                  [&] {
                    return planner->uses_max_iterations ||
                           !planner->needs_lp_solver;
                  });
  scopes.Restrict({"max-iterations"},
                  "does not apply to --algorithm " +
                      PlannerNamesWhere(IsFiniteHorizon) +
                      " (--horizon sets its stages)",
                  [&] { return !IsFiniteHorizon(*planner); });
  scopes.Restrict(
      {"horizon"},
      "applies only with --algorithm " + PlannerNamesWhere(IsFiniteHorizon),
      [&] { return IsFiniteHorizon(*planner); });
  scopes.Restrict(
      {"aperiodicity"},
      "applies only with --algorithm " + PlannerNamesWhere(IsAverageReward),
      [&] { return IsAverageReward(*planner); });
  scopes.Restrict({"gamma"},
                  "does not apply to --algorithm " +
                      PlannerNamesWhere(IsAverageReward) +
                      " (the average reward has no discount)",
                  [&] { return !IsAverageReward(*planner); });
  scopes.Restrict(
      {"q-values", "epsilon"},
      "applies only with --algorithm " + PlannerNamesWhere(IsDiscounted),
      [&] { return IsDiscounted(*planner); });
  const po::options_description threads_group =
      ThreadsDescription(planning.threads);
  scopes.RestrictGroup(
      threads_group,
      "applies only with --algorithm " +
          PlannerNamesWhere([](const Planner& p) { return p.uses_threads; }),
      [&] { return planner->uses_threads; });
  const po::options_description lp_group = LpDescription(lp);
  scopes.RestrictGroup(
      lp_group,
      "applies only with --algorithm " +
          PlannerNamesWhere([](const Planner& p) { return p.needs_lp_solver; }),
      [&] { return planner->needs_lp_solver; });
  po::options_description drawing = OptionGroup("Drawing");
  AddAsciiOption(drawing, ascii, "the policy", output, scopes);
  AddPlotOption(drawing, plot,
                "the values with the policy's arrows on the grid (grid worlds "
                "only)");
  po::options_description options = OptionGroup("");
  options.add(ModelSourceDescription(source))
      .add(solver)
      .add(threads_group)
      .add(lp_group)
      .add(OutputDescription(output, scopes))
      .add(drawing)
      .add(ProgressDescription(quiet));

  po::variables_map variables;
  if (!ParseSubcommand(
          args, options, "Usage: bellman solve [options]",
          "Plans on a known MDP by one of these algorithms:\n" +
              AlgorithmList() +
              "Prints the values and the greedy policy, the "
              "iterations, and how far from\n"
              "optimal the answer is guaranteed to be. Exit code 3 "
              "if the iteration limit\n"
              "stopped it before convergence.",
          variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  CheckOutputFormat(output);
  planner = &FindPlanner(algorithm);
  scopes.Check(variables);
  if (IsFiniteHorizon(*planner) && variables.count("horizon") == 0) {
    throw InvalidInput(std::string("--algorithm ") + planner->name +
                       " needs --horizon, the number of decisions");
  }
  std::string error;
  if (!planning.IsValid(&error)) throw InvalidInput(error);
  PlannerLp planner_lp;
  planner_lp.options = ToLpOptions(lp);
  const std::unique_ptr<LpSolver> lp_solver =
      planner->needs_lp_solver ? CreateSolver(lp) : nullptr;
  planner_lp.solver = lp_solver.get();

  CheckPlotFile(plot);
  OutputFiles outputs;
  outputs.Add("--output", output.output);
  const std::vector<StagePicture> stage_pictures =
      IsFiniteHorizon(*planner) && !plot.empty()
          ? StagePictures(plot, planning.horizon)
          : std::vector<StagePicture>{};
  if (!plot.empty()) outputs.Add("--plot", plot);
  for (const StagePicture& stage : stage_pictures) {
    if (stage.stage > 0) outputs.Add(stage.option, stage.path);
  }

  ProgressLine progress(quiet);
  progress.Show("building the model...");
  LoadedModel model = LoadModel(source);
  planning.gamma = DiscountFor(variables, model, planning.gamma);
  CheckGridPlot(plot, model);
  PlanningResult result;
  nlohmann::json lp_fields = nlohmann::json::object();
  LpResult lp_result;
  if (lp_solver) {
    progress.Show("solving the LP of V* on " + lp_solver->name() + "...");
    planner_lp.result = &lp_result;
  } else {
    progress.Show(std::string(planner->name) + "...");
    ShowIterations(progress, *planner, planning);
  }
  result = RunPlanner(*planner, model.mdp, planning, planner_lp);
  // Values that overflowed, or an LP the backend did not solve, are no
  // answer: nothing is written. An LP's message names its backend.
  if (lp_solver && result.summary.termination == Termination::kFailed) {
    throw InvalidInput(result.summary.message);
  }
  if (!result.summary.answered()) {
    throw InvalidInput(result.summary.algorithm + " " + result.summary.message);
  }
  if (lp_solver) {
    lp_fields = LpJson(lp_solver->name(), lp_result, output.timings);
  }
  progress.Clear();
  if (!stage_pictures.empty()) {
    for (const StagePicture& stage : stage_pictures) {
      GridPicture picture;
      picture.title = internal::StrFormat(
          "%s: %s, t = %d (%d steps to go)", model.name.c_str(),
          result.summary.algorithm.c_str(), stage.stage,
          planning.horizon - stage.stage);
      picture.value_label = internal::StrFormat("V_%d(s)", stage.stage);
      picture.values = result.stage_values[stage.stage];
      picture.policy = &result.stage_policies[stage.stage];
      SetPicture(outputs, stage.option, [&](PictureFormat format) {
        return DrawGridPicture(model.mdp, picture, format);
      });
    }
  } else if (!plot.empty()) {
    GridPicture picture;
    picture.title = model.name + ": " + result.summary.algorithm;
    if (IsAverageReward(*planner)) picture.value_label = "h(s)";
    picture.values = result.values;
    picture.policy = &result.policy;
    SetPicture(outputs, "--plot", [&](PictureFormat format) {
      return DrawGridPicture(model.mdp, picture, format);
    });
  }
  const std::vector<double> q_s_a =
      q_values ? QValues(model.mdp, result.values, planning.gamma)
               : std::vector<double>{};
  outputs.Set("--output",
              output.format == "json"
                  ? SolveJson(std::move(model), *planner, planning, result,
                              q_s_a, lp_fields, output.timings)
                  : SolveText(model, *planner, planning, result, q_s_a, ascii));
  outputs.Write();
  if (!result.summary.converged()) {
    std::cerr << "bellman: warning: " << result.summary.algorithm << " "
              << result.summary.message << "\n";
    return kExitNotConverged;
  }
  return kExitOk;
}

}  // namespace bellman
