#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bellman/algorithms/lp/irl.h"
#include "bellman/algorithms/planning/planning.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/json_fields.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/cli/plot_option.h"
#include "bellman/tools/cli/policy_source.h"
#include "bellman/tools/commands/lp_commands.h"
#include "bellman/tools/drawing/picture.h"
#include "bellman/tools/drawing/render.h"
#include "bellman/tools/drawing/study_pictures.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/tools/process/progress.h"

namespace bellman {
namespace po = boost::program_options;
namespace {

// A range start:stop:step lists at most this many values.
constexpr int kMaxL1Values = 10000;

double ParseNumber(const std::string& word, const char* what) {
  size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(word, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != word.size() || !std::isfinite(value)) {
    throw InvalidInput(internal::StrFormat("--l1: %s '%s' is not a number",
                                           what, word.c_str()));
  }
  return value;
}

// "0.5", "0,0.5,1" or "0:2:0.25" (start:stop:step, stop included).
std::vector<double> ParseL1Values(const std::string& text) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  const char separator = text.find(':') != std::string::npos ? ':' : ',';
  while (std::getline(in, part, separator)) parts.push_back(part);
  std::vector<double> values;
  if (separator == ':') {
    if (parts.size() != 3) {
      throw InvalidInput("--l1: a range is start:stop:step, got '" + text +
                         "'");
    }
    const double start = ParseNumber(parts[0], "start");
    const double stop = ParseNumber(parts[1], "stop");
    const double step = ParseNumber(parts[2], "step");
    if (!(step > 0.0) || stop < start) {
      throw InvalidInput("--l1: the range " + text +
                         " needs step > 0 and stop >= start");
    }
    // Multiples of the step rather than repeated additions, so 0:2:0.1 ends
    // at 2 and not at 1.9999999999999998; the stop is included up to
    // rounding.
    for (int k = 0; start + k * step <= stop + 1e-9 * step; ++k) {
      if (k == kMaxL1Values) {
        throw InvalidInput(
            internal::StrFormat("--l1: the range %s has more than %d values",
                                text.c_str(), kMaxL1Values));
      }
      values.push_back(start + k * step);
    }
  } else {
    for (const std::string& word : parts) {
      values.push_back(ParseNumber(word, "value"));
    }
  }
  if (values.empty()) throw InvalidInput("--l1 needs a value");
  for (const double l1 : values) {
    if (l1 < 0.0) {
      throw InvalidInput("--l1 must be >= 0, got " +
                         internal::FormatNumber(l1));
    }
  }
  return values;
}

// One l1 value's IRL solve and its re-planning.
struct IrlRun {
  double l1 = 0.0;
  IrlResult result;
  IrlReplanning replanning;
};

nlohmann::json AgreementJson(const IrlReplanning& replanning) {
  const auto one = [](const PolicyAgreement& agreement) {
    return nlohmann::json{{"exact", agreement.exact},
                          {"within_ties", agreement.within_ties}};
  };
  return {{"course_rerun", one(replanning.course_rerun.agreement)},
          {"lp_model", one(replanning.lp_model.agreement)}};
}

// The fields of one solve, shared by the single run and each point of a path;
// the wall-clock ones only when `timings`.
nlohmann::json RunJson(const Mdp& mdp, const IrlRun& run, bool timings) {
  const IrlResult& result = run.result;
  nlohmann::json json = {
      {"l1", run.l1},
      {"objective", result.objective},
      {"reward", ShownStates(mdp, result.reward)},
      {"reward_l1_norm", result.reward_l1_norm},
      {"nonzeros", result.nonzeros},
      {"min_advantage", NumberOrNull(result.min_advantage)},
      {"expert_optimal", result.expert_optimal},
      {"agreement", AgreementJson(run.replanning)},
      // Not the summary's message, which holds a time: JSON without
      // --timings is the same on every run.
      {"algorithm", result.summary.algorithm},
      {"termination", TerminationName(result.summary.termination)},
      {"iterations", result.summary.iterations},
  };
  if (timings) json["seconds"] = result.summary.seconds;
  json.update(LpJson(result.lp_backend, result.lp, timings));
  return json;
}

struct Setting {
  const LoadedModel& model;
  const IrlOptions& options;
  const DeterministicPolicy& expert;
  std::string expert_source;
  bool timings;  // --timings: wall-clock fields in the JSON
};

nlohmann::json HeaderJson(const Setting& setting, IrlFormulation formulation) {
  nlohmann::json json = ModelJson(setting.model);
  json.update({
      {"gamma", setting.options.gamma},
      {"rmax", setting.options.rmax},
      {"formulation", IrlFormulationName(formulation)},
      {"tolerance", setting.options.tolerance},
      {"expert_source", setting.expert_source},
      {"expert_policy", ShownStates(setting.model.mdp, setting.expert)},
  });
  return json;
}

std::string Percent(double fraction) {
  return internal::StrFormat("%.1f%%", 100.0 * fraction);
}

std::string HeaderText(const Setting& setting, IrlFormulation formulation) {
  const Mdp& mdp = setting.model.mdp;
  return internal::StrFormat(
      "%s: %d states, %d actions, gamma %s\n"
      "Expert: %s\n"
      "IRL (Ng & Russell 2000): rmax %s, %s formulation\n",
      setting.model.name.c_str(), mdp.num_shown_states(), mdp.num_actions(),
      internal::FormatNumber(setting.options.gamma).c_str(),
      setting.expert_source.c_str(),
      internal::FormatNumber(setting.options.rmax).c_str(),
      IrlFormulationName(formulation));
}

// For models without a drawable grid: one line per state.
std::string PolicyTable(const Mdp& mdp, const IrlRun& run,
                        const DeterministicPolicy& expert) {
  std::string text =
      internal::StrFormat("%-12s %10s  %-10s %-12s %s\n", "state", "R(s)",
                          "expert", "course", "LP model");
  const auto action = [&](const DeterministicPolicy& policy, int s) {
    return mdp.is_terminal(s) ? std::string("(terminal)")
                              : mdp.action_name(policy[s]);
  };
  const char* format = NeedsExponents(run.result.reward)
                           ? "%-12s %10.3e  %-10s %-12s %s\n"
                           : "%-12s %10.4f  %-10s %-12s %s\n";
  for (int s = 0; s < mdp.num_shown_states(); ++s) {
    text += internal::StrFormat(
        format, mdp.state_name(s).c_str(), run.result.reward[s],
        action(expert, s).c_str(),
        action(run.replanning.course_rerun.plan.policy, s).c_str(),
        action(run.replanning.lp_model.plan.policy, s).c_str());
  }
  return text;
}

std::string RunText(const Setting& setting, const IrlRun& run, bool ascii) {
  const Mdp& mdp = setting.model.mdp;
  const IrlResult& result = run.result;
  const IrlReplanning& replanning = run.replanning;
  std::string text = HeaderText(setting, result.formulation);
  text += internal::StrFormat("l1 %s: %s\n\n",
                              internal::FormatNumber(run.l1).c_str(),
                              result.summary.message.c_str());
  const bool draw = mdp.grid() && mdp.grid()->cols <= kMaxDrawnColumns;
  if (draw) {
    const std::vector<double> shown =
        WithoutRoundOff(result.reward, setting.options);
    text +=
        "Recovered reward R(s)\n" + RenderValueGrid(*mdp.grid(), shown) + "\n";
    text += "Expert policy (" + PolicyGridKey(*mdp.grid()) + ")\n" +
            RenderPolicyGrid(mdp, setting.expert, ascii) + "\n";
  } else if (mdp.grid()) {
    text += TooWideToDrawNote(*mdp.grid(), "the reward and the policies");
  } else {
    text += PolicyTable(mdp, run, setting.expert) + "\n";
  }
  text += internal::StrFormat(
      "Under R the expert is %s: its least advantage over another action is "
      "%.3g (tolerance %s).\n||R||_1 = %.6g, %s with R != 0.\n\n",
      result.expert_optimal ? "optimal" : "NOT optimal", result.min_advantage,
      internal::FormatNumber(setting.options.tolerance).c_str(),
      result.reward_l1_norm,
      internal::Counted(result.nonzeros, "state").c_str());
  text += internal::StrFormat(
      "Re-planned on R by policy iteration, agreement with the expert "
      "(exact / within ties):\n"
      "  course re-run (R(s') paid on arrival, a terminal's once): %s / %s\n"
      "  the LP's own model (R(s) in every state, terminals' forever): %s / "
      "%s\n\n",
      Percent(replanning.course_rerun.agreement.exact).c_str(),
      Percent(replanning.course_rerun.agreement.within_ties).c_str(),
      Percent(replanning.lp_model.agreement.exact).c_str(),
      Percent(replanning.lp_model.agreement.within_ties).c_str());
  if (draw) {
    text += "Re-planned policy, course re-run (ties to the lowest action)\n" +
            RenderPolicyGrid(mdp, replanning.course_rerun.plan.policy, ascii) +
            "\n";
    text += "Re-planned policy, the LP's own model\n" +
            RenderPolicyGrid(mdp, replanning.lp_model.plan.policy, ascii);
  }
  return text;
}

std::string RunJsonText(const Setting& setting, const IrlRun& run) {
  const Mdp& mdp = setting.model.mdp;
  nlohmann::json json = HeaderJson(setting, run.result.formulation);
  json.update(RunJson(mdp, run, setting.timings));
  json["replanned_policy"] =
      ShownStates(mdp, run.replanning.course_rerun.plan.policy);
  json["replanned_policy_lp_model"] =
      ShownStates(mdp, run.replanning.lp_model.plan.policy);
  if (setting.timings) json["build_seconds"] = setting.model.build_seconds;
  return json.dump(2) + "\n";
}

std::string PathText(const Setting& setting, const std::vector<IrlRun>& runs,
                     const IrlThreshold& threshold) {
  std::string text = HeaderText(setting, runs.front().result.formulation);
  text +=
      internal::StrFormat("LP %s\n\n", runs.front().result.lp_backend.c_str());
  text += internal::StrFormat("%8s %14s %10s %9s %19s %19s\n", "l1",
                              "objective", "||R||_1", "non-zero",
                              "course exact/ties", "LP model exact/ties");
  for (const IrlRun& run : runs) {
    const PolicyAgreement& course = run.replanning.course_rerun.agreement;
    const PolicyAgreement& lp = run.replanning.lp_model.agreement;
    text += internal::StrFormat(
        "%8s %14.9g %10.4g %9d %9.3f / %5.3f %9.3f / %5.3f%s\n",
        internal::FormatNumber(run.l1).c_str(), run.result.objective,
        run.result.reward_l1_norm, run.result.nonzeros, course.exact,
        course.within_ties, lp.exact, lp.within_ties,
        run.result.expert_optimal ? "" : "  expert NOT optimal");
  }
  text += internal::StrFormat(
      "\nR = 0 is the only optimum for every l1 above %s (the largest "
      "sum_s min_a D_a(s) R with ||R||_1 <= 1; %s).\n",
      internal::FormatNumber(threshold.l1).c_str(), threshold.message.c_str());
  return text;
}

std::string PathJsonText(const Setting& setting,
                         const std::vector<IrlRun>& runs,
                         const IrlThreshold& threshold) {
  nlohmann::json json = HeaderJson(setting, runs.front().result.formulation);
  json["lp_backend"] = runs.front().result.lp_backend;
  nlohmann::json path = nlohmann::json::array();
  const Mdp& mdp = setting.model.mdp;
  for (const IrlRun& run : runs) {
    nlohmann::json point = RunJson(mdp, run, setting.timings);
    point["replanned_policy"] =
        ShownStates(mdp, run.replanning.course_rerun.plan.policy);
    point["replanned_policy_lp_model"] =
        ShownStates(mdp, run.replanning.lp_model.plan.policy);
    path.push_back(std::move(point));
  }
  json["path"] = std::move(path);
  json["collapse_l1"] = threshold.l1;
  json["collapse_lp"] =
      LpJson(runs.front().result.lp_backend, threshold.lp, setting.timings);
  if (setting.timings) json["build_seconds"] = setting.model.build_seconds;
  return json.dump(2) + "\n";
}

void WarnIfNeeded(const IrlRun& run) {
  // Each warning on a line of its own, not after a progress line.
  const auto warning = [&]() -> std::ostream& {
    ClearProgressForWarning();
    return std::cerr << "bellman irl: warning: l1 "
                     << internal::FormatNumber(run.l1) << ": ";
  };
  for (const Replanning* replanning :
       {&run.replanning.course_rerun, &run.replanning.lp_model}) {
    if (!replanning->plan.summary.converged()) {
      warning() << "re-planning " << replanning->plan.summary.message << "\n";
    }
  }
  if (run.result.lp.call_status != LpCallStatus::kOk) {
    warning() << run.result.summary.message << "\n";
  }
  if (!run.result.expert_optimal) {
    warning() << "the expert is not optimal under the recovered reward "
                 "(least advantage "
              << internal::FormatNumber(run.result.min_advantage)
              << "): the LP's answer is less accurate than its tolerance\n";
  }
}

// One l1 value's picture: the recovered reward with the re-planned policy
// (grid worlds only); several values' picture: the path.
void Plot(OutputFiles& outputs, const Setting& setting,
          const std::vector<IrlRun>& runs) {
  const Mdp& mdp = setting.model.mdp;
  if (runs.size() == 1) {
    const IrlRun& run = runs.front();
    const std::vector<double> shown =
        WithoutRoundOff(run.result.reward, setting.options);
    const GridPicture picture = IrlRewardPicture(
        internal::StrFormat(
            "%s: R(s) at l1 %s (%s) and the policy re-planned on it",
            setting.model.name.c_str(), internal::FormatNumber(run.l1).c_str(),
            run.result.lp_backend.c_str()),
        shown, run.replanning.course_rerun.plan.policy,
        run.replanning.course_rerun.agreement);
    SetPicture(outputs, "--plot", [&](PictureFormat format) {
      return DrawGridPicture(mdp, picture, format);
    });
    return;
  }
  std::vector<IrlPathPoint> path;
  for (const IrlRun& run : runs) {
    path.push_back({run.l1, run.result.objective, run.result.reward_l1_norm});
  }
  const CurvePicture picture = IrlPathPicture(
      internal::StrFormat("%s: the l1 path of IRL (%s)",
                          setting.model.name.c_str(),
                          runs.front().result.lp_backend.c_str()),
      path);
  SetPicture(outputs, "--plot",
             [&](PictureFormat format) { return DrawCurves(picture, format); });
}

}  // namespace

int RunIrl(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  IrlOptions irl;
  LpCommandOptions lp;
  OutputOptions output;
  std::string l1_text = internal::FormatNumber(irl.l1);
  std::string formulation = IrlFormulationName(irl.formulation);
  std::string policy_file;
  bool ascii = false;
  bool quiet = false;
  std::string plot;

  po::options_description irl_group = OptionGroup("Inverse RL");
  irl_group.add_options()(
      "gamma",
      po::value(&irl.gamma)
          ->default_value(irl.gamma, internal::FormatNumber(irl.gamma)),
      (std::string("discount factor in [0, 1), of the IRL and of the default "
                   "expert") +
       kFileDiscountHelp)
          .c_str())("rmax",
                    po::value(&irl.rmax)->default_value(
                        irl.rmax, internal::FormatNumber(irl.rmax)),
                    "bound on |R(s)|, > 0")(
      "l1", po::value(&l1_text)->default_value(l1_text),
      "weight lambda of ||R||_1, >= 0; a list a,b,c or a range "
      "start:stop:step tabulates the path and the lambda above which R = 0")(
      "formulation", po::value(&formulation)->default_value(formulation),
      internal::StrFormat(
          "one of: %s; auto is dense up to %d states, sparse above",
          internal::JoinNames(IrlFormulationNames()).c_str(),
          kIrlDenseStateLimit)
          .c_str())(
      "policy", po::value(&policy_file)->value_name("FILE"),
      "the expert: one action per state (an index or the model's name), as "
      "a JSON array, `bellman solve --format json` output, or "
      "whitespace-separated text; rows of probabilities must put each "
      "state's mass on one action (default: value iteration at the course's "
      "defaults on the same world)");
  OptionScopes scopes;
  po::options_description drawing = OptionGroup("Drawing");
  AddAsciiOption(drawing, ascii, "policies", output, scopes);
  AddPlotOption(drawing, plot,
                "the recovered reward with the re-planned policy (grid worlds "
                "only), or with several --l1 values the path: objective and "
                "||R||_1 against lambda");
  po::options_description options = OptionGroup("");
  options.add(ModelSourceDescription(source))
      .add(irl_group)
      .add(LpDescription(lp))
      .add(OutputDescription(output, scopes))
      .add(drawing)
      .add(ProgressDescription(quiet));

  po::variables_map variables;
  if (!ParseSubcommand(
          args, options, "Usage: bellman irl [options]",
          "Recovers a reward R(s) under which the expert's policy is optimal, "
          "by Ng &\nRussell's linear program (the course's section 3.3); "
          "re-plans on it by policy\niteration and compares the new policy "
          "with the expert's. docs/irl.md explains\nthe model and the "
          "output.",
          variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  CheckOutputFormat(output);
  scopes.Check(variables);
  const std::vector<double> l1_values = ParseL1Values(l1_text);
  irl.formulation = ParseIrlFormulation(formulation);
  irl.l1 = l1_values.front();
  std::string error;
  if (!irl.IsValid(&error)) throw InvalidInput(error);
  const LpOptions lp_options = ToLpOptions(lp);
  const std::unique_ptr<LpSolver> solver = CreateSolver(lp);

  CheckPlotFile(plot);
  OutputFiles outputs;
  outputs.Add("--output", output.output);
  if (!plot.empty()) outputs.Add("--plot", plot);

  ProgressLine progress(quiet);
  progress.Show("building the model...");
  const LoadedModel model = LoadModel(source);
  const Mdp& mdp = model.mdp;
  irl.gamma = DiscountFor(variables, model, irl.gamma);
  if (!irl.IsValid(&error)) throw InvalidInput(error);
  if (l1_values.size() == 1) CheckGridPlot(plot, model);
  progress.Show("choosing the expert...");
  const ChosenPolicy chosen = ChoosePolicy(policy_file, mdp, irl.gamma);
  const DeterministicPolicy& expert = OneActionPerState(
      chosen, mdp,
      "inverse RL (Ng & Russell) needs one action per state, the expert's "
      "(docs/irl.md)");
  const std::string& expert_source = chosen.source;
  const Setting setting{model, irl, expert, expert_source, output.timings};

  std::vector<IrlRun> runs;
  for (const double l1 : l1_values) {
    if (l1_values.size() == 1) {
      progress.Show("solving the IRL LP on " + solver->name() + "...");
    } else {
      progress.Update("IRL l1 path on " + solver->name(),
                      static_cast<double>(runs.size()),
                      static_cast<double>(l1_values.size()), "LPs",
                      "l1 " + internal::FormatNumber(l1));
    }
    IrlOptions point = irl;
    point.l1 = l1;
    IrlRun run{l1, SolveIrl(mdp, expert, point, *solver, lp_options), {}};
    if (!run.result.solved()) {
      throw InvalidInput(
          internal::StrFormat("l1 %s: %s", internal::FormatNumber(l1).c_str(),
                              run.result.summary.message.c_str()));
    }
    run.replanning = ReplanOnReward(mdp, expert, run.result.reward, point);
    WarnIfNeeded(run);
    runs.push_back(std::move(run));
  }

  if (runs.size() > 1) progress.Show("the l1 above which R = 0...");
  const IrlThreshold threshold =
      runs.size() > 1 ? IrlL1Threshold(mdp, expert, irl, *solver, lp_options)
                      : IrlThreshold{};
  progress.Clear();
  if (runs.size() > 1 && !threshold.found()) {
    throw InvalidInput("the l1 threshold's LP: " + threshold.message);
  }
  if (!plot.empty()) Plot(outputs, setting, runs);
  const bool json = output.format == "json";
  if (runs.size() == 1) {
    outputs.Set("--output", json ? RunJsonText(setting, runs.front())
                                 : RunText(setting, runs.front(), ascii));
  } else {
    outputs.Set("--output", json ? PathJsonText(setting, runs, threshold)
                                 : PathText(setting, runs, threshold));
  }
  outputs.Write();
  return kExitOk;
}

}  // namespace bellman
