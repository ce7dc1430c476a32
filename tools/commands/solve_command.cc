#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "bellman/algorithms/lp/lp_planning.h"
#include "bellman/algorithms/planning/planning.h"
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
nlohmann::json SolveJsonHeader(const LoadedModel& model,
                               const PlanningOptions& options,
                               const Summary& summary, bool timings) {
  nlohmann::json json = ModelJson(model);
  json.update({
      {"gamma", options.gamma},
      {"algorithm", summary.algorithm},
      {"tolerance", options.tolerance},
      {"max_iterations", options.max_iterations},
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
  if (options.algorithm == PlanningAlgorithm::kModifiedPolicyIteration) {
    json["evaluation_sweeps"] = options.evaluation_sweeps;
  }
  return json;
}

// Consumes the model: on a large lake the JSON text is a third the size of the
// model, so the model is released before the text is made, and the peak memory
// is the solve.
std::string SolveJson(LoadedModel&& model, const PlanningOptions& options,
                      const PlanningResult& result,
                      const nlohmann::json& lp_fields, bool timings) {
  nlohmann::json json =
      SolveJsonHeader(model, options, result.summary, timings);
  json.update(lp_fields);
  json["policy"] = ShownStates(model.mdp, result.policy);
  std::vector<double> values = ShownStates(model.mdp, result.values);
  { const Mdp released = std::move(model.mdp); }
  json["values"] = std::move(values);
  return json.dump(2) + "\n";
}

std::string SolveText(const LoadedModel& model, const PlanningOptions& options,
                      const PlanningResult& result, bool ascii) {
  const Mdp& mdp = model.mdp;
  std::string text = StrFormat(
      "%s: %d states, %d actions, gamma %s, %s\n\n", model.name.c_str(),
      mdp.num_shown_states(), mdp.num_actions(),
      FormatNumber(options.gamma).c_str(), result.summary.algorithm.c_str());
  if (mdp.grid() && mdp.grid()->cols <= kMaxDrawnColumns) {
    text += "Values\n" + RenderValueGrid(*mdp.grid(), result.values) + "\n";
    text += "Policy (" + PolicyGridKey(*mdp.grid()) + ")\n" +
            RenderPolicyGrid(mdp, result.policy, ascii) + "\n";
  } else if (mdp.grid()) {
    text += StrFormat(
        "(a %dx%d grid is too large to draw as text; --format json "
        "gives every value)\n\n",
        mdp.grid()->rows, mdp.grid()->cols);
  } else {
    text += RenderValueTable(mdp, result.values, result.policy) + "\n";
  }
  text += result.summary.BriefReport() +
          StrFormat("; model built in %.3g s\n", model.build_seconds);
  return text;
}

// Shows each sweep or improvement step on `progress`: value iteration,
// Gauss-Seidel and modified PI toward the count their geometric convergence
// predicts, policy iteration (a few slow steps, no such estimate) by count
// alone.
void ShowIterations(ProgressLine& progress, PlanningOptions& planning) {
  if (!progress.shown()) return;
  const std::string name = PlanningAlgorithmName(planning.algorithm);
  const bool sweeps =
      planning.algorithm == PlanningAlgorithm::kValueIteration ||
      planning.algorithm == PlanningAlgorithm::kGaussSeidel;
  const std::string unit = sweeps ? "sweeps" : "improvement steps";
  const double tolerance = planning.tolerance;
  const bool estimated =
      planning.algorithm != PlanningAlgorithm::kPolicyIteration;
  planning.on_iteration = [&progress, name, unit, tolerance, estimated,
                           estimate = GeometricEstimate(tolerance)](
                              int iteration, double change) mutable {
    // Policy iteration stops when no action switches, not on the tolerance.
    const std::string detail =
        std::isnan(change) ? std::string()
        : estimated        ? StrFormat("change %.3g (tolerance %s)", change,
                                       FormatNumber(tolerance).c_str())
                           : StrFormat("change %.3g", change);
    if (estimated) {
      progress.UpdateTowardEstimate(name, iteration,
                                    estimate.TotalIterations(iteration, change),
                                    unit, detail);
    } else {
      progress.Update(name, iteration, 0.0, unit, detail);
    }
  };
}

}  // namespace

int RunSolve(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  PlanningOptions planning;
  OutputOptions output;
  LpCommandOptions lp;
  std::string algorithm = PlanningAlgorithmName(planning.algorithm);
  bool ascii = false;
  bool quiet = false;
  std::string plot;

  const std::string algorithm_names = JoinNames(PlanningAlgorithmNames());
  po::options_description solver = OptionGroup("Planning");
  solver.add_options()("algorithm",
                       po::value(&algorithm)->default_value(algorithm),
                       ("one of: " + algorithm_names).c_str())(
      "gamma",
      po::value(&planning.gamma)
          ->default_value(planning.gamma, FormatNumber(planning.gamma)),
      "discount factor in [0, 1); 1 only if every policy reaches a terminal "
      "state")(
      "tolerance",
      po::value(&planning.tolerance)
          ->default_value(planning.tolerance, FormatNumber(planning.tolerance)),
      "stop after the first sweep whose sup-norm change is below this "
      "(modified policy iteration: whose Bellman residual is; policy "
      "iteration stops when no action changes, lp solves exactly)")(
      "max-iterations",
      IntegerValue(&planning.max_iterations, 1)
          ->default_value(planning.max_iterations),
      "sweeps (value iteration) or improvement steps (policy iteration) at "
      "most; not for lp")(
      "evaluation-sweeps",
      IntegerValue(&planning.evaluation_sweeps, 1)
          ->default_value(planning.evaluation_sweeps),
      "modified policy iteration: sweeps of T_pi per improvement step");
  OptionScopes scopes;
  const auto algorithm_is = [&](std::initializer_list<PlanningAlgorithm> any) {
    return std::find(any.begin(), any.end(), planning.algorithm) != any.end();
  };
  scopes.Restrict(
      {"evaluation-sweeps"},
      "applies only with --algorithm modified-policy-iteration", [&] {
        return algorithm_is({PlanningAlgorithm::kModifiedPolicyIteration});
      });
  scopes.Restrict(
      {"tolerance"},
      "applies only with --algorithm value-iteration, "
      "gauss-seidel or modified-policy-iteration",
      [&] {
        return algorithm_is({PlanningAlgorithm::kValueIteration,
                             PlanningAlgorithm::kGaussSeidel,
                             PlanningAlgorithm::kModifiedPolicyIteration});
      });
  scopes.Restrict(
      {"max-iterations"},
      "does not apply to --algorithm lp (--lp-iteration-limit "
      "limits the LP)",
      [&] { return !algorithm_is({PlanningAlgorithm::kLinearProgram}); });
  const po::options_description lp_group = LpDescription(lp);
  scopes.RestrictGroup(lp_group, "applies only with --algorithm lp", [&] {
    return algorithm_is({PlanningAlgorithm::kLinearProgram});
  });
  po::options_description drawing = OptionGroup("Drawing");
  AddAsciiOption(drawing, ascii, "the policy", output, scopes);
  AddPlotOption(drawing, plot,
                "the values with the policy's arrows on the grid (grid worlds "
                "only)");
  po::options_description options = OptionGroup("");
  options.add(ModelSourceDescription(source))
      .add(solver)
      .add(lp_group)
      .add(OutputDescription(output, scopes))
      .add(drawing)
      .add(ProgressDescription(quiet));

  po::variables_map variables;
  if (!ParseSubcommand(args, options, "Usage: bellman solve [options]",
                       "Plans on a known MDP: value iteration (the course's: "
                       "V0 = 0, synchronous\n"
                       "sweeps), Gauss-Seidel, policy iteration, modified "
                       "policy iteration, or the\n"
                       "linear program of V* on an LP backend. Prints the "
                       "values and the greedy\n"
                       "policy, the iterations, and how far from optimal the "
                       "answer is guaranteed\n"
                       "to be. Exit code 3 if the iteration limit stopped it "
                       "before convergence.",
                       variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  CheckOutputFormat(output);
  planning.algorithm = ParsePlanningAlgorithm(algorithm);
  scopes.Check(variables);
  std::string error;
  if (!planning.IsValid(&error)) throw InvalidInput(error);
  const bool by_lp = planning.algorithm == PlanningAlgorithm::kLinearProgram;
  const LpOptions lp_options = ToLpOptions(lp);
  const std::unique_ptr<LpSolver> lp_solver =
      by_lp ? CreateSolver(lp) : nullptr;

  CheckPlotFile(plot);
  OutputFiles outputs;
  outputs.Add("--output", output.output);
  if (!plot.empty()) outputs.Add("--plot", plot);

  ProgressLine progress(quiet);
  progress.Show("building the model...");
  LoadedModel model = LoadModel(source);
  CheckGridPlot(plot, model);
  PlanningResult result;
  nlohmann::json lp_fields = nlohmann::json::object();
  if (by_lp) {
    progress.Show("solving the LP of V* on " + lp_solver->name() + "...");
    LpResult lp_result;
    result = PlanByLinearProgram(model.mdp, planning, *lp_solver, lp_options,
                                 &lp_result);
    if (result.summary.termination == Termination::kFailed) {
      throw InvalidInput(result.summary.message);
    }
    lp_fields = LpJson(lp_solver->name(), lp_result, output.timings);
  } else {
    progress.Show(std::string(PlanningAlgorithmName(planning.algorithm)) +
                  "...");
    ShowIterations(progress, planning);
    result = Plan(model.mdp, planning);
    // Values that overflowed are no answer: nothing is written.
    if (!result.summary.answered()) {
      throw InvalidInput(result.summary.algorithm + " " +
                         result.summary.message);
    }
  }
  progress.Clear();
  if (!plot.empty()) {
    GridPicture picture;
    picture.title = model.name + ": " + result.summary.algorithm;
    picture.values = result.values;
    picture.policy = &result.policy;
    SetPicture(outputs, "--plot", [&](PictureFormat format) {
      return DrawGridPicture(model.mdp, picture, format);
    });
  }
  outputs.Set("--output", output.format == "json"
                              ? SolveJson(std::move(model), planning, result,
                                          lp_fields, output.timings)
                              : SolveText(model, planning, result, ascii));
  outputs.Write();
  if (!result.summary.converged()) {
    std::cerr << "bellman: warning: " << result.summary.algorithm << " "
              << result.summary.message << "\n";
    return kExitNotConverged;
  }
  return kExitOk;
}

}  // namespace bellman
