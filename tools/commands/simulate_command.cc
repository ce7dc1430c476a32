#include <nlohmann/json.hpp>

#include "bellman/algorithms/learning/simulation.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/json_fields.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/cli/policy_source.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/process/atomic_file.h"

namespace bellman {
namespace po = boost::program_options;
namespace {

// Episodes at most: 2^31, as many samples as TD takes.
constexpr int64_t kMaxEpisodes = int64_t{1} << 31;

struct Simulation {
  std::string policy_source;
  std::string success_words;  // "entering a goal G"
  SimulationResult result;
  double seconds = 0.0;
};

std::string SimulateJson(const LoadedModel& model,
                         const SimulationOptions& options,
                         const Simulation& simulation, bool timings) {
  const SimulationResult& result = simulation.result;
  nlohmann::json json = ModelJson(model);
  json.update({
      {"gamma", options.gamma},
      {"policy_source", simulation.policy_source},
      {"episodes", options.episodes},
      {"max_steps", options.max_steps},
      {"seed", options.seed},
      {"confidence", options.confidence},
      {"success",
       {{"definition", simulation.success_words},
        {"episodes", result.successes},
        {"rate", result.success_rate.value},
        {"lower", result.success_rate.lower},
        {"upper", result.success_rate.upper},
        {"exact", result.exact_success_probability},
        {"exact_within_interval",
         result.success_rate.Contains(result.exact_success_probability)}}},
      {"return",
       {{"mean", result.mean_return.value},
        {"lower", result.mean_return.lower},
        {"upper", result.mean_return.upper},
        {"standard_deviation", NumberOrNull(result.return_standard_deviation)},
        {"exact_truncated", result.exact_truncated_value},
        {"exact", result.exact_value},
        {"truncation_bound", NumberOrNull(result.truncation_bound)},
        {"exact_truncated_within_interval",
         result.mean_return.Contains(result.exact_truncated_value)}}},
      {"mean_steps", result.mean_steps},
      {"truncated_episodes", result.truncated},
  });
  if (timings) {
    json["seconds"] = simulation.seconds;
    json["build_seconds"] = model.build_seconds;
  }
  return json.dump(2) + "\n";
}

std::string Within(bool inside) { return inside ? "inside" : "OUTSIDE"; }

std::string SimulateText(const LoadedModel& model,
                         const SimulationOptions& options,
                         const Simulation& simulation) {
  const SimulationResult& result = simulation.result;
  const Mdp& mdp = model.mdp;
  const std::string level = internal::FormatNumber(100.0 * options.confidence);
  std::string text = internal::StrFormat(
      "%s: %d states, %d actions, gamma %s\nPolicy: %s\n"
      "%s of at most %s from the start distribution, seed %llu\n\n",
      model.name.c_str(), mdp.num_shown_states(), mdp.num_actions(),
      internal::FormatNumber(options.gamma).c_str(),
      simulation.policy_source.c_str(),
      internal::Counted(options.episodes, "episode").c_str(),
      internal::Counted(options.max_steps, "step").c_str(),
      static_cast<unsigned long long>(options.seed));
  text += internal::StrFormat(
      "Success (%s within %d steps): %.4g (%lld of %lld), %s%% interval "
      "[%.4g, %.4g]; exact %.4g, %s\n",
      simulation.success_words.c_str(), options.max_steps,
      result.success_rate.value, static_cast<long long>(result.successes),
      static_cast<long long>(result.episodes), level.c_str(),
      result.success_rate.lower, result.success_rate.upper,
      result.exact_success_probability,
      Within(result.success_rate.Contains(result.exact_success_probability))
          .c_str());
  text += internal::StrFormat(
      "Discounted return: mean %.6g, %s%% interval [%.6g, %.6g] (standard "
      "deviation %.4g)\n"
      "  exact expectation over %d steps %.6g, %s\n"
      "  exact value rho . V^pi %.6g (they differ by at most %.3g)\n",
      result.mean_return.value, level.c_str(), result.mean_return.lower,
      result.mean_return.upper, result.return_standard_deviation,
      options.max_steps, result.exact_truncated_value,
      Within(result.mean_return.Contains(result.exact_truncated_value)).c_str(),
      result.exact_value, result.truncation_bound);
  text += internal::StrFormat(
      "Episodes: %.4g steps on average; %s stopped at the step limit\n",
      result.mean_steps,
      internal::Counted(result.truncated, "episode").c_str());
  return text;
}

}  // namespace

int RunSimulate(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  OutputOptions output;
  SimulationOptions simulation;
  std::string policy_file;

  po::options_description group = OptionGroup("Simulation");
  group.add_options()(
      "policy", po::value(&policy_file)->value_name("FILE"),
      "the policy to run: per state an action (index or name) or a row of "
      "probabilities, as JSON or text (see README); default the optimal "
      "policy by value iteration")(
      "gamma",
      po::value(&simulation.gamma)
          ->default_value(simulation.gamma,
                          internal::FormatNumber(simulation.gamma)),
      (std::string("discount of the return, in [0, 1] (1 where the policy's "
                   "value is finite)") +
       kFileDiscountHelp)
          .c_str())("episodes",
                    IntegerValue<int64_t>(&simulation.episodes, 2, kMaxEpisodes)
                        ->default_value(simulation.episodes),
                    "episodes to run")(
      "max-steps",
      IntegerValue(&simulation.max_steps, 1)
          ->default_value(simulation.max_steps),
      "steps per episode at most (an episode also ends in a terminal state)")(
      "seed", SeedValue(&simulation.seed), "seed of the episodes")(
      "confidence",
      po::value(&simulation.confidence)
          ->default_value(simulation.confidence,
                          internal::FormatNumber(simulation.confidence)),
      "level of the intervals, in (0, 1)");
  OptionScopes scopes;
  po::options_description options = OptionGroup("");
  options.add(ModelSourceDescription(source))
      .add(group)
      .add(OutputDescription(output, scopes));

  po::variables_map variables;
  if (!ParseSubcommand(
          args, options, "Usage: bellman simulate [options]",
          "Runs a policy for Monte-Carlo episodes from the start distribution "
          "and reports\nthe success rate (episodes that reach a goal, or a "
          "terminal state where the\nmodel declares no goals, within "
          "--max-steps) and the mean discounted return,\neach with its "
          "interval, against the exact values from the model.",
          variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  CheckOutputFormat(output);
  scopes.Check(variables);
  std::string error;
  if (!simulation.IsValid(&error)) throw InvalidInput(error);
  OutputFiles outputs;
  outputs.Add("--output", output.output);

  const LoadedModel model = LoadModel(source);
  const Mdp& mdp = model.mdp;
  simulation.gamma = DiscountFor(variables, model, simulation.gamma);
  if (!simulation.IsValid(&error)) throw InvalidInput(error);
  // The default policy is optimal at the simulated discount, by value
  // iteration, which takes gamma = 1 only on a stochastic shortest path.
  const ChosenPolicy chosen = ChoosePolicy(policy_file, mdp, simulation.gamma);
  Simulation run;
  run.policy_source = chosen.source;
  run.success_words = "entering " + GoalWords(mdp);
  const Stopwatch stopwatch;
  run.result = SimulatePolicy(mdp, chosen.policy.probabilities, GoalStates(mdp),
                              simulation);
  run.seconds = stopwatch.Seconds();
  outputs.Set("--output",
              output.format == "json"
                  ? SimulateJson(model, simulation, run, output.timings)
                  : SimulateText(model, simulation, run));
  outputs.Write();
  return kExitOk;
}

}  // namespace bellman
