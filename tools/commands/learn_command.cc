#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "bellman/algorithms/learning/control.h"
#include "bellman/algorithms/planning/greedy.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/json_fields.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/cli/plot_option.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/drawing/picture.h"
#include "bellman/tools/drawing/render.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/tools/process/progress.h"

namespace bellman {
namespace po = boost::program_options;
namespace {

// The learning curve is printed at about this many points in text.
constexpr int kCurveLines = 10;
// Steps at most: 2^40, about three days at 10^7 steps a second.
constexpr int64_t kMaxSteps = int64_t{1} << 40;

// What planning says of the model, to judge the learner by.
struct Reference {
  std::vector<double> q_s_a;   // Q*
  std::vector<double> values;  // V* = max_a Q*
  DeterministicPolicy policy;  // greedy in Q*, ties to the lowest action
  double start_value = 0.0;    // rho . V*
};

Reference Plan(const Mdp& mdp, double gamma) {
  Reference reference;
  reference.q_s_a = OptimalQValues(mdp, gamma);
  const int A = mdp.num_actions();
  reference.values.assign(mdp.num_states(), 0.0);
  reference.policy.assign(mdp.num_states(), 0);
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_terminal(s)) continue;
    const auto begin = reference.q_s_a.begin() + static_cast<size_t>(s) * A;
    // An unavailable action's Q is NaN: only the available ones compete.
    reference.policy[s] = mdp.first_available_action(s);
    for (int a = 0; a < A; ++a) {
      if (mdp.is_available(s, a) && begin[a] > begin[reference.policy[s]]) {
        reference.policy[s] = a;
      }
    }
    reference.values[s] = begin[reference.policy[s]];
    reference.start_value += mdp.start_distribution()[s] * reference.values[s];
  }
  return reference;
}

// max |Q - Q*| over the non-terminal pairs the learner updated at least
// once, and over all of them.
struct QErrors {
  double visited = 0.0;
  double all = 0.0;
};
QErrors Errors(const Mdp& mdp, const ControlResult& result,
               const Reference& reference) {
  QErrors errors;
  const int A = mdp.num_actions();
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (mdp.is_terminal(s)) continue;
    for (int a = 0; a < A; ++a) {
      if (!mdp.is_available(s, a)) continue;
      const size_t pair = static_cast<size_t>(s) * A + a;
      const double error = std::abs(result.q_s_a[pair] - reference.q_s_a[pair]);
      errors.all = std::max(errors.all, error);
      if (result.visits_s_a[pair] > 0) {
        errors.visited = std::max(errors.visited, error);
      }
    }
  }
  return errors;
}

struct Learned {
  ControlResult result;
  Reference reference;
  QErrors errors;
  PolicyAgreement agreement;
};

// An S x A array as one row per shown state.
template <typename T>
std::vector<std::vector<T>> StateRows(const Mdp& mdp,
                                      const std::vector<T>& by_state_action) {
  const int A = mdp.num_actions();
  const std::vector<T> shown = ShownStates(mdp, by_state_action, A);
  std::vector<std::vector<T>> rows;
  for (size_t begin = 0; begin < shown.size(); begin += A) {
    rows.emplace_back(shown.begin() + begin, shown.begin() + begin + A);
  }
  return rows;
}

nlohmann::json CurveJson(const ControlResult& result) {
  nlohmann::json curve = nlohmann::json::array();
  for (const ControlCurvePoint& point : result.curve) {
    curve.push_back({{"step", point.step},
                     {"epsilon", point.epsilon},
                     {"greedy_value", point.greedy_value},
                     {"q_error", NumberOrNull(point.q_error)}});
  }
  return curve;
}

std::string LearnJson(const LoadedModel& model, const ControlOptions& options,
                      const Learned& learned, bool timings) {
  const Mdp& mdp = model.mdp;
  const ControlResult& result = learned.result;
  nlohmann::json json = ModelJson(model);
  json.update({
      {"method", ControlMethodName(options.method)},
      {"gamma", options.gamma},
      {"steps", options.steps},
      {"max_episode_steps", options.max_episode_steps},
      {"start", EpisodeStartName(options.start)},
      {"epsilon",
       {{"decay", EpsilonDecayName(options.epsilon.decay)},
        {"start", options.epsilon.start},
        {"end", options.epsilon.end},
        {"steps", options.epsilon.steps}}},
      {"learning_rate",
       {{"rule", LearningRateRuleName(options.learning_rate.rule)},
        {"scale", options.learning_rate.scale},
        {"power", options.learning_rate.power},
        {"offset", options.learning_rate.offset}}},
      {"initial_q", options.initial_q},
      {"seed", options.seed},
      {"episodes", result.episodes},
      {"q_values", StateRows(mdp, result.q_s_a)},
      {"visits", StateRows(mdp, result.visits_s_a)},
      {"optimal_q_values", StateRows(mdp, learned.reference.q_s_a)},
      {"policy", ShownStates(mdp, result.greedy_policy)},
      {"optimal_policy", ShownStates(mdp, learned.reference.policy)},
      {"value", result.greedy_value},
      {"optimal_value", learned.reference.start_value},
      {"q_error", learned.errors.all},
      {"q_error_visited", learned.errors.visited},
      {"agreement",
       {{"exact", learned.agreement.exact},
        {"within_ties", learned.agreement.within_ties}}},
      {"learning_curve", CurveJson(result)},
      {"algorithm", result.summary.algorithm},
      {"termination", TerminationName(result.summary.termination)},
      {"message", result.summary.message},
  });
  if (timings) {
    json["seconds"] = result.summary.seconds;
    json["build_seconds"] = model.build_seconds;
  }
  return json.dump(2) + "\n";
}

std::string LearnText(const LoadedModel& model, const ControlOptions& options,
                      const Learned& learned, bool ascii) {
  const Mdp& mdp = model.mdp;
  const ControlResult& result = learned.result;
  std::string text = internal::StrFormat(
      "%s: %d states, %d actions, gamma %s\n"
      "%s: %s, episodes from %s of at most %d steps; epsilon %s %s -> %s; "
      "learning rate %s\n\n",
      model.name.c_str(), mdp.num_shown_states(), mdp.num_actions(),
      internal::FormatNumber(options.gamma).c_str(),
      ControlMethodName(options.method),
      internal::Counted(options.steps, "step").c_str(),
      options.start == EpisodeStart::kExploring ? "uniform non-terminal states"
                                                : "rho",
      options.max_episode_steps, EpsilonDecayName(options.epsilon.decay),
      internal::FormatNumber(options.epsilon.start).c_str(),
      internal::FormatNumber(options.epsilon.decay == EpsilonDecay::kConstant
                                 ? options.epsilon.start
                                 : options.epsilon.end)
          .c_str(),
      LearningRateRuleName(options.learning_rate.rule));
  if (!result.curve.empty()) {
    text +=
        "Learning curve (the greedy policy's exact value)\n"
        "        step    epsilon  rho . V^greedy  max |Q - Q*|\n";
    const size_t every = std::max<size_t>(1, result.curve.size() / kCurveLines);
    for (size_t k = 0; k < result.curve.size(); ++k) {
      if (k % every != 0 && k + 1 != result.curve.size()) continue;
      const ControlCurvePoint& point = result.curve[k];
      text +=
          internal::StrFormat("  %10lld  %9.4f  %14.6f  %12.4g\n",
                              static_cast<long long>(point.step), point.epsilon,
                              point.greedy_value, point.q_error);
    }
    text += "\n";
  }
  if (mdp.grid() && mdp.grid()->cols <= kMaxDrawnColumns) {
    text += "Greedy policy of the learned Q (" + PolicyGridKey(*mdp.grid()) +
            ")\n" + RenderPolicyGrid(mdp, result.greedy_policy, ascii) + "\n";
  } else if (mdp.grid()) {
    text += TooWideToDrawNote(*mdp.grid(), "the policy");
  }
  text += internal::StrFormat(
      "Greedy policy: rho . V = %.6f, optimum rho . V* = %.6f (gap %.3g); "
      "agrees with the optimal policy on %.1f%% of the states (%.1f%% "
      "within ties)\n"
      "max |Q - Q*| = %.4g over every pair, %.4g over the pairs visited\n",
      result.greedy_value, learned.reference.start_value,
      learned.reference.start_value - result.greedy_value,
      100.0 * learned.agreement.exact, 100.0 * learned.agreement.within_ties,
      learned.errors.all, learned.errors.visited);
  text += result.summary.BriefReport() + "\n";
  return text;
}

// The learning curve on a log axis: the greedy policy's gap to the optimum
// (0, an optimal policy, sits on the bottom edge) and max |Q - Q*|.
CurvePicture CurvePictureOf(const std::string& title,
                            const ControlResult& result, double optimum) {
  CurvePicture picture{.title = title,
                       .x_label = "steps",
                       .y_label = "gap of the greedy policy, and Q's error",
                       .log_x = false,
                       .log_y = true,
                       .curves = {}};
  Curve gap{"rho . V* − rho . V^greedy", {}, {}};
  Curve error{"max |Q − Q*|", {}, {}};
  for (const ControlCurvePoint& point : result.curve) {
    gap.x.push_back(static_cast<double>(point.step));
    gap.y.push_back(optimum - point.greedy_value);
    error.x.push_back(static_cast<double>(point.step));
    error.y.push_back(point.q_error);
  }
  picture.curves.push_back(std::move(gap));
  picture.curves.push_back(std::move(error));
  return picture;
}

std::string MethodHelp() {
  std::string help;
  for (const ControlMethodInfo& info : ControlMethods()) {
    if (!help.empty()) help += "; ";
    help += std::string(info.name) + ": " + info.description;
  }
  return help;
}

}  // namespace

int RunLearn(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  OutputOptions output;
  ControlOptions control;
  control.start = EpisodeStart::kExploring;
  control.epsilon.decay = EpsilonDecay::kLinear;
  control.epsilon.end = 0.1;
  control.epsilon.steps = 0.0;  // half of --steps unless given
  std::string method = ControlMethodName(control.method);
  std::string start = EpisodeStartName(control.start);
  std::string decay = EpsilonDecayName(control.epsilon.decay);
  std::string rule = LearningRateRuleName(control.learning_rate.rule);
  bool ascii = false;
  bool quiet = false;
  std::string plot;
  const auto number = [](double& value) {
    return po::value(&value)->default_value(value,
                                            internal::FormatNumber(value));
  };

  po::options_description learning = OptionGroup("Model-free control");
  learning.add_options()("method", po::value(&method)->default_value(method),
                         MethodHelp().c_str())("gamma", number(control.gamma),
                                               (std::string("discount factor "
                                                            "in [0, 1)") +
                                                kFileDiscountHelp)
                                                   .c_str())(
      "steps",
      IntegerValue<int64_t>(&control.steps, 1, kMaxSteps)
          ->default_value(control.steps),
      "transitions sampled in all")(
      "max-episode-steps",
      IntegerValue(&control.max_episode_steps, 1)
          ->default_value(control.max_episode_steps),
      "an episode restarts after this many steps (or in a terminal state)")(
      "start", po::value(&start)->default_value(start),
      "where episodes start: rho (the start distribution) or exploring (a "
      "uniformly drawn non-terminal state, so that every pair is visited)")(
      "initial-q", number(control.initial_q),
      "Q(s, a) of every non-terminal pair at the start")(
      "seed", SeedValue(&control.seed), "seed of the episodes")(
      "curve-points",
      IntegerValue(&control.curve_points, 0)
          ->default_value(control.curve_points),
      "points of the learning curve, each one exact evaluation of the "
      "greedy policy (0: none)");
  po::options_description exploration =
      OptionGroup("Exploration (epsilon-greedy)");
  exploration.add_options()(
      "epsilon-decay", po::value(&decay)->default_value(decay),
      "constant (epsilon-start throughout), linear (from start to end over "
      "epsilon-steps, then end) or exponential (end + (start - end) "
      "exp(-t / epsilon-steps))")("epsilon-start",
                                  number(control.epsilon.start),
                                  "epsilon at step 0, in [0, 1]")(
      "epsilon-end", number(control.epsilon.end),
      "epsilon reached by linear, approached by exponential, in [0, 1]")(
      "epsilon-steps", number(control.epsilon.steps),
      "steps of the linear ramp, or the exponential's time constant (0: half "
      "of --steps)");
  po::options_description rate = OptionGroup("Learning rate");
  rate.add_options()(
      "learning-rate", po::value(&rule)->default_value(rule),
      "constant (alpha), visits (alpha / (n(s,a) + offset)^power) or steps "
      "(alpha / (t + offset)^power)")(
      "alpha", number(control.learning_rate.scale), "the rate's scale, > 0")(
      "alpha-power", number(control.learning_rate.power),
      "power of the count, >= 0 (converges for 1/2 < power <= 1)")(
      "alpha-offset", number(control.learning_rate.offset),
      "offset of the count, >= 0");
  OptionScopes scopes;
  po::options_description drawing = OptionGroup("Drawing");
  AddAsciiOption(drawing, ascii, "the greedy policy", output, scopes);
  AddPlotOption(
      drawing, plot,
      "the learning curve: the greedy policy's gap to the optimum and "
      "max |Q - Q*| against steps, on a log axis");
  po::options_description options = OptionGroup("");
  options.add(ModelSourceDescription(source))
      .add(learning)
      .add(exploration)
      .add(rate)
      .add(OutputDescription(output, scopes))
      .add(drawing)
      .add(ProgressDescription(quiet));
  scopes.Restrict({"epsilon-end", "epsilon-steps"},
                  "applies only with --epsilon-decay linear or exponential",
                  [&] { return decay != "constant"; });
  scopes.Restrict({"alpha-power", "alpha-offset"},
                  "applies only with --learning-rate visits or steps",
                  [&] { return rule != "constant"; });

  po::variables_map variables;
  if (!ParseSubcommand(
          args, options, "Usage: bellman learn [options]",
          "Model-free control: learns Q(s, a) from sampled transitions alone "
          "by Q-learning,\nSARSA or expected SARSA with epsilon-greedy "
          "exploration, and judges it against\nQ* from planning: the greedy "
          "policy's exact value, max |Q - Q*|, and the learning\ncurve.",
          variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  CheckOutputFormat(output);
  control.method = ParseControlMethod(method);
  control.start = ParseEpisodeStart(start);
  control.epsilon.decay = ParseEpsilonDecay(decay);
  control.learning_rate.rule = ParseLearningRateRule(rule);
  scopes.Check(variables);
  if (control.epsilon.steps == 0.0) {
    control.epsilon.steps = std::max(1.0, 0.5 * control.steps);
  }
  std::string error;
  if (!control.IsValid(&error)) throw InvalidInput(error);
  CheckPlotFile(plot);
  if (!plot.empty() && control.curve_points == 0) {
    throw InvalidInput(
        "--plot draws the learning curve, which --curve-points 0 does not "
        "record");
  }
  OutputFiles outputs;
  outputs.Add("--output", output.output);
  if (!plot.empty()) outputs.Add("--plot", plot);

  ProgressLine progress(quiet);
  progress.Show("building the model...");
  const LoadedModel model = LoadModel(source);
  const Mdp& mdp = model.mdp;
  control.gamma = DiscountFor(variables, model, control.gamma);
  if (!control.IsValid(&error)) throw InvalidInput(error);
  progress.Show("planning Q*...");
  Learned learned;
  learned.reference = Plan(mdp, control.gamma);
  control.reference_q_s_a = learned.reference.q_s_a;
  if (progress.shown()) {
    control.on_progress = [&](int64_t steps) {
      progress.Update(ControlMethodName(control.method),
                      static_cast<double>(steps),
                      static_cast<double>(control.steps), "steps", "");
    };
  }
  learned.result = LearnControl(mdp, control);
  progress.Clear();
  if (!learned.result.summary.answered()) {
    throw InvalidInput(learned.result.summary.algorithm + " " +
                       learned.result.summary.message + " (--alpha " +
                       internal::FormatNumber(control.learning_rate.scale) +
                       ")");
  }
  learned.errors = Errors(mdp, learned.result, learned.reference);
  learned.agreement = ComparePolicies(
      mdp, learned.result.greedy_policy, learned.reference.policy,
      learned.reference.values, control.gamma, kDefaultTieTolerance);
  if (!plot.empty()) {
    const CurvePicture picture = CurvePictureOf(
        std::string(ControlMethodName(control.method)) + " on " + model.name,
        learned.result, learned.reference.start_value);
    SetPicture(outputs, "--plot", [&](PictureFormat format) {
      return DrawCurves(picture, format);
    });
  }
  outputs.Set("--output",
              output.format == "json"
                  ? LearnJson(model, control, learned, output.timings)
                  : LearnText(model, control, learned, ascii));
  outputs.Write();
  return kExitOk;
}

}  // namespace bellman
