// `bellman report`: the course study of one world in one folder.
#include <cmark-gfm-core-extensions.h>
#include <cmark-gfm.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "algorithms/greedy.h"
#include "algorithms/irl.h"
#include "algorithms/planning.h"
#include "backends/lp_registry.h"
#include "mdp/error.h"
#include "mdp/stopwatch.h"
#include "mdp/strings.h"
#include "tools/atomic_file.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/json_fields.h"
#include "tools/model_source.h"
#include "tools/picture.h"

namespace bellman {
namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace {

// Per-state tables and arrays go into the report only up to this many states:
// beyond it the pictures carry the values, and the text stays readable.
constexpr int kMaxTabulatedStates = 1024;

// Every number in report.md is printed by this rule, so that a script can find
// each number of results.json in the text (tests/cli_report_test.cc does).
std::string Number(double value) {
  if (std::isnan(value)) return "n/a";
  return StrFormat("%.4g", value);
}

std::string Percent(double fraction) { return Number(100.0 * fraction) + "%"; }

// Progress on stderr, one line per stage, only when a person is watching.
class Progress {
 public:
  explicit Progress(bool quiet) : shown_(!quiet && ::isatty(2) == 1) {}
  void Stage(const std::string& what) {
    if (shown_) std::cerr << "report: " << what << "..." << std::flush;
    stage_ = Stopwatch();
  }
  void Done() {
    if (shown_) std::cerr << StrFormat(" done (%.2f s)\n", stage_.Seconds());
  }

 private:
  bool shown_;
  Stopwatch stage_;
};

// The report as it is assembled: its Markdown text, its numbers, and the
// pictures that go beside it.
class Report {
 public:
  Report(const fs::path& folder, const Mdp& mdp) : folder_(folder), mdp_(mdp) {}

  void Text(const std::string& markdown) { markdown_ += markdown; }
  nlohmann::json& results() { return results_; }
  const std::string& markdown() const { return markdown_; }

  // Writes the picture as FILE.png into the folder and links it in the text.
  void Picture(const std::string& file, const std::string& caption,
               const std::string& bytes) {
    WriteFileAtomically((folder_ / file).string(), bytes);
    markdown_ += "![" + caption + "](" + file + ")\n\n";
  }
  bool has_grid() const { return mdp_.grid().has_value(); }
  bool tabulated() const { return mdp_.num_states() <= kMaxTabulatedStates; }

  // A per-state table: a grid of numbers on grid worlds, else a list.
  void StateTable(std::span<const double> values) {
    if (!tabulated()) return;
    if (has_grid()) {
      const GridLayout& grid = *mdp_.grid();
      std::string header = "|";
      std::string rule = "|";
      for (int col = 0; col < grid.cols; ++col) {
        header += StrFormat(" %d |", col);
        rule += "---:|";
      }
      markdown_ += header + "\n" + rule + "\n";
      for (int row = 0; row < grid.rows; ++row) {
        markdown_ += "|";
        for (int col = 0; col < grid.cols; ++col) {
          markdown_ += ' ';
          markdown_ += Number(values[row * grid.cols + col]);
          markdown_ += " |";
        }
        markdown_ += "\n";
      }
    } else {
      markdown_ += "| state | value |\n|---|---:|\n";
      for (int s = 0; s < mdp_.num_states(); ++s) {
        markdown_ +=
            "| " + mdp_.state_name(s) + " | " + Number(values[s]) + " |\n";
      }
    }
    markdown_ += "\n";
  }

 private:
  fs::path folder_;
  const Mdp& mdp_;
  std::string markdown_;
  nlohmann::json results_;
};

nlohmann::json SummaryJson(const Summary& summary) {
  return {{"algorithm", summary.algorithm},
          {"iterations", summary.iterations},
          {"converged", summary.converged()},
          {"residual", NumberOrNull(summary.bellman_residual)},
          {"bound", NumberOrNull(summary.value_error_bound)}};
}

void PlanningSection(const Mdp& mdp, double gamma, Report& report) {
  const PlanningAlgorithm kAlgorithms[] = {
      PlanningAlgorithm::kValueIteration, PlanningAlgorithm::kGaussSeidel,
      PlanningAlgorithm::kPolicyIteration,
      PlanningAlgorithm::kModifiedPolicyIteration};
  std::vector<PlanningResult> results;
  for (const PlanningAlgorithm algorithm : kAlgorithms) {
    PlanningOptions options;
    options.algorithm = algorithm;
    options.gamma = gamma;
    results.push_back(Plan(mdp, options));
  }
  const PlanningResult& vi = results[0];
  const PlanningResult& pi = results[2];
  report.Text(
      "## 1. Planning\n\n"
      "Each planner at the course's settings (tolerance 1e-3 on the sup-norm "
      "change, at most 1000 iterations). The residual is ‖TV − V‖ of the "
      "answer; the bound ‖V − V*‖ <= residual / (1 - gamma) holds for "
      "every one of them.\n\n"
      "| algorithm | iterations | converged | residual | bound on the "
      "value error |\n|---|---:|---|---:|---:|\n");
  nlohmann::json planners = nlohmann::json::array();
  for (const PlanningResult& result : results) {
    const Summary& summary = result.summary;
    report.Text(StrFormat("| %s | %s | %s | %s | %s |\n",
                          summary.algorithm.c_str(),
                          Number(summary.iterations).c_str(),
                          summary.converged() ? "yes" : "**no**",
                          Number(summary.bellman_residual).c_str(),
                          Number(summary.value_error_bound).c_str()));
    planners.push_back(SummaryJson(summary));
  }
  report.Text("\n");
  report.results()["planning"] = {{"planners", planners}};

  const PolicyAgreement agreement = ComparePolicies(
      mdp, vi.policy, pi.policy, pi.values, gamma, kDefaultTieTolerance);
  report.results()["planning"]["vi_vs_pi"] = {
      {"exact_percent", 100.0 * agreement.exact},
      {"within_ties_percent", 100.0 * agreement.within_ties}};
  report.Text(StrFormat(
      "Value iteration's policy agrees with policy iteration's on %s of the "
      "non-terminal states exactly and on %s within ties (the VI action is "
      "among the best under PI's exact values).\n\n",
      Percent(agreement.exact).c_str(),
      Percent(agreement.within_ties).c_str()));

  if (report.has_grid()) {
    GridPicture values;
    values.title = "Value iteration: V and its greedy policy";
    values.values = vi.values;
    values.policy = &vi.policy;
    report.Picture("vi_values.png", "Value iteration values and policy",
                   DrawGridPicture(mdp, values, PictureFormat::kPng));
    values.title = "Policy iteration: V and its policy";
    values.values = pi.values;
    values.policy = &pi.policy;
    report.Picture("pi_values.png", "Policy iteration values and policy",
                   DrawGridPicture(mdp, values, PictureFormat::kPng));
    PolicyComparisonPicture comparison;
    comparison.title = "Value iteration against policy iteration";
    comparison.first_label = "policy iteration";
    comparison.second_label = "value iteration";
    comparison.first = &pi.policy;
    comparison.second = &vi.policy;
    comparison.disagreeing_states = agreement.disagreeing_states;
    report.Picture("vi_vs_pi.png", "Value iteration against policy iteration",
                   DrawPolicyComparison(mdp, comparison, PictureFormat::kPng));
  }
  report.Text("Values by value iteration:\n\n");
  report.StateTable(vi.values);
  if (report.tabulated()) {
    report.results()["planning"]["vi_values"] = vi.values;
  }

  CurvePicture curves;
  curves.title = "Convergence: sup-norm change per iteration";
  curves.x_label = "iteration";
  curves.y_label = "‖V_k − V_(k−1)‖";
  curves.log_y = true;
  for (const PlanningResult& result : results) {
    Curve curve{result.summary.algorithm, {}, result.summary.change_history};
    for (size_t k = 0; k < curve.y.size(); ++k) curve.x.push_back(k + 1.0);
    curves.curves.push_back(std::move(curve));
  }
  report.Picture("convergence.png", "Convergence of the planners",
                 DrawCurves(curves, PictureFormat::kPng));
}

void IrlSection(const Mdp& mdp, double gamma, Report& report) {
  const std::vector<std::string> backends = AvailableLpBackends();
  report.Text(
      "## 2. Inverse reinforcement learning\n\n"
      "Ng & Russell's linear program recovers a reward R(s) under which value "
      "iteration's policy (the expert) is optimal, with |R| <= 1 and weight "
      "0.5 on ‖R‖₁ (docs/irl.md). Each LP backend solves it; re-planning on "
      "R (paid on arrival, as the course re-runs value iteration) gives a "
      "policy to compare with the expert's. |R(s)| below 1e-8 is shown as "
      "0: the simplex's round-off.\n\n");
  if (backends.empty()) {
    report.Text("No LP backend is compiled in, so this section is empty.\n\n");
    return;
  }
  PlanningOptions course;
  course.gamma = gamma;
  const DeterministicPolicy expert = Plan(mdp, course).policy;
  IrlOptions options;
  options.gamma = gamma;
  report.Text(
      "| backend | objective | ‖R‖₁ | states with R != 0 | expert optimal "
      "under R | agreement (exact) | agreement (within ties) |\n"
      "|---|---:|---:|---:|---|---:|---:|\n");
  nlohmann::json runs = nlohmann::json::array();
  std::vector<std::pair<std::string, IrlResult>> solved;
  // Pictures follow the table: (file, caption, bytes).
  std::vector<std::array<std::string, 3>> pictures;
  for (const std::string& backend : backends) {
    const std::unique_ptr<LpSolver> solver = CreateLpSolver(backend);
    IrlResult result = SolveIrl(mdp, expert, options, *solver);
    if (!result.solved()) {
      throw InvalidInput("IRL on " + backend + ": " + result.message);
    }
    // The simplex leaves round-off of 1e-14 where R is 0; the same threshold
    // that counts the nonzeros shows it as 0.
    for (double& r : result.reward) {
      if (std::abs(r) <= options.tolerance * options.rmax) r = 0.0;
    }
    const IrlReplanning replanned =
        ReplanOnReward(mdp, expert, result.reward, options);
    const PolicyAgreement& agreement = replanned.course_rerun.agreement;
    report.Text(StrFormat(
        "| %s | %s | %s | %s | %s | %s | %s |\n", backend.c_str(),
        Number(result.objective).c_str(), Number(result.reward_l1_norm).c_str(),
        Number(result.nonzeros).c_str(), result.expert_optimal ? "yes" : "no",
        Percent(agreement.exact).c_str(),
        Percent(agreement.within_ties).c_str()));
    nlohmann::json run = {
        {"backend", backend},
        {"objective", result.objective},
        {"reward_l1_norm", result.reward_l1_norm},
        {"nonzeros", result.nonzeros},
        {"expert_optimal", result.expert_optimal},
        {"agreement_exact_percent", 100.0 * agreement.exact},
        {"agreement_within_ties_percent", 100.0 * agreement.within_ties}};
    if (report.tabulated()) run["reward"] = result.reward;
    runs.push_back(std::move(run));
    solved.emplace_back(backend, std::move(result));
    if (report.has_grid()) {
      const IrlResult& last = solved.back().second;
      const DeterministicPolicy& replanned_policy =
          replanned.course_rerun.plan.policy;
      GridPicture reward;
      reward.title = "Recovered reward R(s), " + backend;
      reward.value_label = "R(s)";
      reward.values = last.reward;
      pictures.push_back({"irl_reward_" + backend + ".png",
                          "Recovered reward (" + backend + ")",
                          DrawGridPicture(mdp, reward, PictureFormat::kPng)});
      PolicyComparisonPicture comparison;
      comparison.title =
          "Expert against the policy re-planned on R, " + backend;
      comparison.first_label = "expert (value iteration)";
      comparison.second_label = "re-planned on R";
      comparison.first = &expert;
      comparison.second = &replanned_policy;
      comparison.disagreeing_states = agreement.disagreeing_states;
      pictures.push_back(
          {"irl_replanned_" + backend + ".png",
           "Expert against the re-planned policy (" + backend + ")",
           DrawPolicyComparison(mdp, comparison, PictureFormat::kPng)});
    }
  }
  report.Text("\n");
  for (const auto& [file, caption, bytes] : pictures) {
    report.Picture(file, caption, bytes);
  }
  report.Text("The recovered reward (" + solved.front().first + "):\n\n");
  report.StateTable(solved.front().second.reward);
  report.results()["irl"] = {{"runs", runs}};

  // The lambda path on the first backend, up to just past the threshold where
  // R = 0 becomes optimal.
  const std::unique_ptr<LpSolver> solver = CreateLpSolver(backends.front());
  const IrlThreshold threshold = IrlL1Threshold(mdp, expert, options, *solver);
  if (!threshold.found()) {
    throw InvalidInput("the IRL l1 threshold: " + threshold.message);
  }
  constexpr int kPathPoints = 12;
  Curve objective{"LP objective", {}, {}};
  Curve norm{"‖R‖₁", {}, {}};
  nlohmann::json path = nlohmann::json::array();
  for (int k = 0; k < kPathPoints; ++k) {
    IrlOptions point = options;
    point.l1 = 1.1 * threshold.l1 * k / (kPathPoints - 1);
    const IrlResult result = SolveIrl(mdp, expert, point, *solver);
    if (!result.solved()) {
      throw InvalidInput(StrFormat("IRL at l1 %s: %s", Number(point.l1).c_str(),
                                   result.message.c_str()));
    }
    objective.x.push_back(point.l1);
    objective.y.push_back(result.objective);
    norm.x.push_back(point.l1);
    norm.y.push_back(result.reward_l1_norm);
    path.push_back({{"l1", point.l1},
                    {"objective", result.objective},
                    {"reward_l1_norm", result.reward_l1_norm}});
  }
  report.results()["irl"]["l1_threshold"] = threshold.l1;
  report.results()["irl"]["l1_path"] = path;
  report.Text(StrFormat(
      "The l1 weight trades the margin for sparsity: above lambda* = %s "
      "(%s), R = 0 is the only optimum.\n\n"
      "| lambda | objective | ‖R‖₁ |\n|---:|---:|---:|\n",
      Number(threshold.l1).c_str(), backends.front().c_str()));
  for (size_t k = 0; k < objective.x.size(); ++k) {
    report.Text(StrFormat("| %s | %s | %s |\n", Number(objective.x[k]).c_str(),
                          Number(objective.y[k]).c_str(),
                          Number(norm.y[k]).c_str()));
  }
  report.Text("\n");
  CurvePicture curves;
  curves.title = "The l1 path of IRL (" + backends.front() + ")";
  curves.x_label = "lambda, the weight of ‖R‖₁";
  curves.curves = {objective, norm};
  report.Picture("irl_path.png", "The l1 path",
                 DrawCurves(curves, PictureFormat::kPng));
}

// report.md as an HTML page, through cmark-gfm (GitHub's CommonMark, with its
// table extension), so the two say the same.
std::string MarkdownToHtml(const std::string& markdown,
                           const std::string& title) {
  cmark_gfm_core_extensions_ensure_registered();
  cmark_parser* parser = cmark_parser_new(CMARK_OPT_DEFAULT);
  cmark_syntax_extension* table = cmark_find_syntax_extension("table");
  cmark_parser_attach_syntax_extension(parser, table);
  cmark_parser_feed(parser, markdown.data(), markdown.size());
  cmark_node* document = cmark_parser_finish(parser);
  char* body = cmark_render_html(document, CMARK_OPT_DEFAULT,
                                 cmark_parser_get_syntax_extensions(parser));
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<title>" +
      title +
      "</title>\n<style>\n"
      "body { font-family: 'DejaVu Sans', sans-serif; max-width: 60em; "
      "margin: 2em auto; padding: 0 1em; color: #222; }\n"
      "table { border-collapse: collapse; margin: 1em 0; }\n"
      "th, td { border: 1px solid #ccc; padding: 0.2em 0.6em; }\n"
      "img { max-width: 100%; }\n</style>\n</head>\n<body>\n" +
      std::string(body) + "</body>\n</html>\n";
  free(body);
  cmark_node_free(document);
  cmark_parser_free(parser);
  return html;
}

// The report is made in a sibling folder and renamed into place at the end, so
// an error leaves no half-written report. An existing report is replaced; any
// other existing folder is left alone.
class ReportFolder {
 public:
  explicit ReportFolder(const fs::path& target) : target_(target) {
    std::error_code error;
    if (fs::exists(target, error)) {
      if (!fs::is_directory(target, error)) {
        throw InvalidInput(target.string() +
                           ": exists and is not a folder; --out needs a "
                           "folder to write the report into");
      }
      if (!fs::is_empty(target, error) &&
          !fs::exists(target / "results.json", error)) {
        throw InvalidInput(target.string() +
                           ": a folder that holds something other than a "
                           "Bellman report; choose another --out");
      }
    }
    const fs::path parent =
        target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(parent, error)) {
      throw InvalidInput(parent.string() + ": no such folder to put " +
                         target.filename().string() + " in");
    }
    staging_ = parent / ("." + target.filename().string() + ".partial-" +
                         std::to_string(::getpid()));
    fs::remove_all(staging_, error);
    if (!fs::create_directory(staging_, error)) {
      throw InvalidInput(staging_.string() +
                         ": cannot create: " + error.message());
    }
  }
  ~ReportFolder() {
    std::error_code error;
    if (!staging_.empty()) fs::remove_all(staging_, error);
  }
  const fs::path& staging() const { return staging_; }

  void Commit() {
    std::error_code error;
    const fs::path previous = staging_.string() + ".previous";
    const bool replacing = fs::exists(target_, error);
    if (replacing) fs::rename(target_, previous, error);
    if (error) {
      throw InvalidInput(target_.string() +
                         ": cannot replace: " + error.message());
    }
    fs::rename(staging_, target_, error);
    if (error) {
      if (replacing) fs::rename(previous, target_);
      throw InvalidInput(target_.string() +
                         ": cannot write: " + error.message());
    }
    staging_.clear();
    if (replacing) fs::remove_all(previous, error);
  }

 private:
  fs::path target_;
  fs::path staging_;
};

}  // namespace

int RunReport(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  std::string out = "bellman-report";
  double gamma = 0.9;
  bool quiet = false;
  po::options_description report_group = OptionGroup("Report");
  report_group.add_options()(
      "out", po::value(&out)->default_value(out)->value_name("DIR"),
      "the folder to write report.md, report.html, results.json and the "
      "pictures into (an existing report there is replaced)")(
      "gamma", po::value(&gamma)->default_value(gamma, FormatNumber(gamma)),
      "discount factor in [0, 1) of every part")(
      "quiet,q", po::bool_switch(&quiet),
      "no progress lines on stderr (they appear only when stderr is a "
      "terminal)");
  po::options_description options = OptionGroup("");
  options.add(ModelSourceDescription(source)).add(report_group);
  po::variables_map variables;
  if (!ParseSubcommand(
          args, options, "Usage: bellman report [options]",
          "Runs the course's study on one world and writes it up in a folder "
          "a person can\nopen: planning by every planner (values, policies, "
          "convergence), inverse RL\non every LP backend (the recovered "
          "reward, the re-planned policy, the l1 path),\nwith pictures, "
          "report.md, the same as report.html, and every number in\n"
          "results.json.",
          variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  if (!(gamma >= 0.0 && gamma < 1.0)) {
    throw InvalidInput("--gamma must be in [0, 1), got " + FormatNumber(gamma));
  }
  ReportFolder folder(out);
  Progress progress(quiet);
  progress.Stage("building the model");
  const LoadedModel model = LoadModel(source);
  progress.Done();
  const Mdp& mdp = model.mdp;
  Report report(folder.staging(), mdp);
  report.Text(StrFormat(
      "# Bellman report: %s\n\n%d states, %d actions, discount %s.\n\n",
      model.name.c_str(), mdp.num_states(), mdp.num_actions(),
      Number(gamma).c_str()));
  report.results()["model"] = ModelJson(model);
  report.results()["gamma"] = gamma;
  progress.Stage("planning");
  PlanningSection(mdp, gamma, report);
  progress.Done();
  progress.Stage("inverse RL");
  IrlSection(mdp, gamma, report);
  progress.Done();
  WriteFileAtomically((folder.staging() / "report.md").string(),
                      report.markdown());
  WriteFileAtomically(
      (folder.staging() / "report.html").string(),
      MarkdownToHtml(report.markdown(), "Bellman report: " + model.name));
  WriteFileAtomically((folder.staging() / "results.json").string(),
                      report.results().dump(2) + "\n");
  folder.Commit();
  std::cout << "wrote " << (fs::path(out) / "report.html").string() << "\n";
  return kExitOk;
}

}  // namespace bellman
