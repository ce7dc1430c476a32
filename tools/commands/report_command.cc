// `bellman report`: the course study of one world in one folder.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "bellman/algorithms/study.h"
#include "bellman/backends/lp_registry.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/drawing/picture.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/tools/process/progress.h"
#include "bellman/tools/report/study_report.h"

namespace bellman {
namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace {

// An input file in the folder the report replaces would be gone after the
// run: refused, before any work.
void CheckInputsOutside(const ModelSourceOptions& source,
                        const fs::path& target) {
  std::error_code error;
  const fs::path folder = fs::canonical(target, error);
  if (error) return;  // no folder yet: nothing in it
  for (const auto& [option, file] : source.InputFiles()) {
    const fs::path input = fs::canonical(file, error);
    if (error) continue;  // reading it will say what is wrong
    const fs::path inside = input.lexically_relative(folder);
    if (!inside.empty() && *inside.begin() != "..") {
      throw InvalidInput(option + " " + file + " is inside --out " +
                         target.string() +
                         ", which the report replaces; move it or choose "
                         "another --out");
    }
  }
}

}  // namespace

int RunReport(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  std::string out = "bellman-report";
  double gamma = 0.9;
  uint64_t sample_seed = 1;
  int pg_iterations = PolicyGradientOptions{}.iterations;
  std::string pictures = "png";
  bool quiet = false;
  int study_threads = 0;
  po::options_description report_group = OptionGroup("Report");
  report_group.add_options()(
      "out", po::value(&out)->default_value(out)->value_name("DIR"),
      "the folder to write report.md, report.html, results.json and the "
      "pictures into (an existing report there is replaced)")(
      "gamma",
      po::value(&gamma)->default_value(gamma, internal::FormatNumber(gamma)),
      (std::string("discount factor in [0, 1) of planning, IRL and TD "
                   "(policy gradient is undiscounted over its horizon, as in "
                   "the course)") +
       kFileDiscountHelp)
          .c_str())(
      "seed", SeedValue(&sample_seed),
      "seed of the samples of TD and policy gradient: the same seed gives the "
      "same report")(
      "pictures",
      po::value(&pictures)->default_value(pictures)->value_name("png|svg"),
      "png (cairo) or svg (scales in the browser; every cell an element)")(
      "pg-iterations",
      IntegerValue(&pg_iterations, 1)->default_value(pg_iterations),
      "gradient steps of each estimator's policy-gradient training (with "
      "the default the baseline estimator reaches within 5% of the 8x8 "
      "optimum; fewer for a quick look)");
  po::options_description options = OptionGroup("");
  options.add(ModelSourceDescription(source))
      .add(report_group)
      .add(ThreadsDescription(study_threads))
      .add(ProgressDescription(quiet));
  po::variables_map variables;
  if (!ParseSubcommand(
          args, options, "Usage: bellman report [options]",
          "Runs the course's study on one world and writes it up in a folder "
          "a person can\nopen: planning by every planner (values, policies, "
          "convergence), inverse RL\non every LP backend (the recovered "
          "reward, the re-planned policy, the l1 path),\nTD evaluation "
          "against the exact V^pi, and policy gradient (the estimators'\n"
          "variances, then training with each of them to compare with the "
          "finite-horizon\noptimum): pictures, report.md, the same as "
          "report.html, and every number in\nresults.json.",
          variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  const auto check_gamma = [](double discount) {
    if (!(discount >= 0.0 && discount < 1.0)) {
      throw InvalidInput("--gamma must be in [0, 1), got " +
                         internal::FormatNumber(discount));
    }
  };
  check_gamma(gamma);
  if (pictures != "png" && pictures != "svg") {
    throw InvalidInput("--pictures must be png or svg, got '" + pictures + "'");
  }
  const fs::path target = CheckedReportTarget(out, "--out");
  CheckInputsOutside(source, target);
  PendingFolder folder(target.string());
  // The line that says where the report is, on standard output.
  OutputFiles where;
  where.Add("-", "-");
  ProgressLine progress(quiet);
  // Each stage shows its name while it runs, then how long it took.
  const auto started = [&](std::string_view name) {
    progress.Show("report: " + std::string(name) + "...");
  };
  const auto finished = [&](std::string_view name, double seconds) {
    progress.Finish(internal::StrFormat("report: %s (%.2f s)",
                                        std::string(name).c_str(), seconds));
  };
  std::optional<LoadedModel> model;
  {
    started("building the model");
    const Stopwatch stopwatch;
    model.emplace(LoadModel(source));
    finished("building the model", stopwatch.Seconds());
  }
  const Mdp& mdp = model->mdp;
  gamma = DiscountFor(variables, *model, gamma);
  check_gamma(gamma);
  StudyOptions study_options;
  study_options.gamma = gamma;
  study_options.seed = sample_seed;
  study_options.pg_iterations = pg_iterations;
  study_options.threads = study_threads;
  study_options.on_stage_start = started;
  study_options.on_stage_end = finished;
  if (progress.shown()) {
    study_options.on_training = [&progress](int run, int runs,
                                            std::string_view estimator,
                                            int steps, int total) {
      const std::string stage =
          internal::StrFormat("report: policy gradient %d/%d, %s", run, runs,
                              std::string(estimator).c_str());
      if (steps == 0) {
        progress.Show(stage + "...");
      } else {
        progress.Update(stage, steps, total, "steps", "");
      }
    };
  }
  std::vector<std::unique_ptr<LpSolver>> backends;
  std::vector<const LpSolver*> solvers;
  for (const std::string& name : AvailableLpBackends()) {
    backends.push_back(CreateLpSolver(name));
    solvers.push_back(backends.back().get());
  }
  const StudyResult study = RunStudy(mdp, study_options, solvers);

  WriteStudyReport(
      mdp, model->name, gamma, study,
      pictures == "png" ? PictureFormat::kPng : PictureFormat::kSvg, folder);
  // As with every command's outputs: standard output before the renaming,
  // so that a closed pipe leaves the previous report.
  where.Set("-", "wrote " + (target / "report.html").string() + "\n");
  where.Write();
  folder.Keep();
  return kExitOk;
}

}  // namespace bellman
