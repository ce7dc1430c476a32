// `bellman report`: the course study of one world in one folder.
#include <cmark-gfm-core-extensions.h>
#include <cmark-gfm.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "bellman/algorithms/study.h"
#include "bellman/backends/lp_registry.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/json_fields.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/drawing/picture.h"
#include "bellman/tools/drawing/study_pictures.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/tools/process/progress.h"

namespace bellman {
namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace {

// Per-state tables and arrays go into the report only up to this many states:
// beyond it the pictures carry the values, and the text stays readable.
constexpr int kMaxTabulatedStates = 1024;

// Every number in report.md is printed by this rule, so that a script can find
// each number of results.json in the text (tests/cli_report_test.cc does).
// Integers in full, everything else to 4 significant digits.
std::string Number(double value) {
  if (std::isnan(value)) return "n/a";
  if (value == std::round(value) && std::abs(value) < 1e15) {
    return internal::StrFormat("%.0f", value);
  }
  return internal::StrFormat("%.4g", value);
}

std::string Percent(double fraction) {
  return std::isnan(fraction) ? Number(fraction)
                              : Number(100.0 * fraction) + "%";
}

// `text` for Markdown's inline text, with every character that could start
// markup escaped by a backslash (CommonMark escapes any ASCII punctuation
// so), so that a name such as "<b>|*x*" reads as itself, in a table cell
// too. '/', '.', '-' and '_' are left alone: file names are full of them,
// and they start no markup inside a word.
std::string MarkdownEscaped(const std::string& text) {
  std::string escaped;
  for (const char c : text) {
    if (std::string_view("\\`*[]<>&|!#").find(c) != std::string_view::npos) {
      escaped += '\\';
    }
    escaped += c;
  }
  return escaped;
}

// The report as it is assembled: its Markdown text, its numbers, and the
// pictures that go beside it.
class Report {
 public:
  Report(PendingFolder& folder, const Mdp& mdp, PictureFormat format)
      : folder_(folder), mdp_(mdp), format_(format) {}

  void Text(const std::string& markdown) { markdown_ += markdown; }
  nlohmann::json& results() { return results_; }
  const std::string& markdown() const { return markdown_; }

  // The format the pictures are drawn in.
  PictureFormat format() const { return format_; }
  // Writes the picture, drawn in format(), as NAME.png or NAME.svg into the
  // folder and links it in the text.
  void Picture(const std::string& name, const std::string& caption,
               const std::string& bytes) {
    const std::string file =
        name + (format_ == PictureFormat::kPng ? ".png" : ".svg");
    folder_.Write(file, bytes);
    markdown_ += "![" + caption + "](" + file + ")\n\n";
  }
  bool has_grid() const { return mdp_.grid().has_value(); }
  bool tabulated() const {
    return mdp_.num_shown_states() <= kMaxTabulatedStates;
  }

  // A per-state table: a grid of numbers on grid worlds, else a list.
  void StateTable(std::span<const double> values) {
    if (!tabulated()) return;
    if (has_grid()) {
      const GridLayout& grid = *mdp_.grid();
      std::string header = "|";
      std::string rule = "|";
      for (int col = 0; col < grid.cols; ++col) {
        header += internal::StrFormat(" %d |", col);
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
      for (int s = 0; s < mdp_.num_shown_states(); ++s) {
        markdown_ += "| " + MarkdownEscaped(mdp_.state_name(s)) + " | " +
                     Number(values[s]) + " |\n";
      }
    }
    markdown_ += "\n";
  }

 private:
  PendingFolder& folder_;
  const Mdp& mdp_;
  PictureFormat format_;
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

void PlanningSection(const Mdp& mdp, const StudyPlanning& planning,
                     Report& report) {
  const PlanningResult& vi = planning.Of(PlanningAlgorithm::kValueIteration);
  const PlanningResult& pi = planning.Of(PlanningAlgorithm::kPolicyIteration);
  report.Text(
      "## 1. Planning\n\n"
      "Each planner at the course's settings (tolerance 1e-3 on the sup-norm "
      "change, at most 1000 iterations). The residual is ‖TV − V‖ of the "
      "answer; the bound ‖V − V*‖ <= residual / (1 - gamma) holds for "
      "every one of them.\n\n"
      "| algorithm | iterations | converged | residual | bound on the "
      "value error |\n|---|---:|---|---:|---:|\n");
  nlohmann::json planners = nlohmann::json::array();
  for (const PlanningResult& result : planning.results) {
    const Summary& summary = result.summary;
    report.Text(internal::StrFormat("| %s | %s | %s | %s | %s |\n",
                                    summary.algorithm.c_str(),
                                    Number(summary.iterations).c_str(),
                                    summary.converged() ? "yes" : "**no**",
                                    Number(summary.bellman_residual).c_str(),
                                    Number(summary.value_error_bound).c_str()));
    planners.push_back(SummaryJson(summary));
  }
  report.Text("\n");
  report.results()["planning"] = {{"planners", planners}};

  const PolicyAgreement& agreement = planning.vi_vs_pi;
  report.results()["planning"]["vi_vs_pi"] = {
      {"exact_percent", 100.0 * agreement.exact},
      {"within_ties_percent", 100.0 * agreement.within_ties}};
  report.Text(internal::StrFormat(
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
    report.Picture("vi_values", "Value iteration values and policy",
                   DrawGridPicture(mdp, values, report.format()));
    values.title = "Policy iteration: V and its policy";
    values.values = pi.values;
    values.policy = &pi.policy;
    report.Picture("pi_values", "Policy iteration values and policy",
                   DrawGridPicture(mdp, values, report.format()));
    GridPicture comparison;
    comparison.title = "Value iteration's policy against policy iteration's";
    comparison.policy = &vi.policy;
    comparison.framed_states = agreement.disagreeing_states;
    comparison.framed_label =
        "the VI action is not among the best under PI's values";
    report.Picture("vi_vs_pi", "Value iteration against policy iteration",
                   DrawGridPicture(mdp, comparison, report.format()));
  }
  report.Text("Values by value iteration:\n\n");
  report.StateTable(vi.values);
  if (report.tabulated()) {
    report.results()["planning"]["vi_values"] = ShownStates(mdp, vi.values);
  }

  CurvePicture curves;
  curves.title = "Convergence: sup-norm change per iteration";
  curves.x_label = "iteration";
  curves.y_label = "‖V_k − V_(k−1)‖";
  curves.log_y = true;
  for (const PlanningResult& result : planning.results) {
    Curve curve{result.summary.algorithm, {}, result.summary.change_history};
    // The last change is the last iteration's; policy iteration has none for
    // its first step, which had nothing to compare with.
    const double first = result.summary.iterations - curve.y.size() + 1.0;
    for (size_t k = 0; k < curve.y.size(); ++k) curve.x.push_back(first + k);
    curves.curves.push_back(std::move(curve));
  }
  report.Picture("convergence", "Convergence of the planners",
                 DrawCurves(curves, report.format()));
}

// The l1 path, or why it is left out.
void IrlPath(const StudyIrl& irl, Report& report) {
  const auto leave_out = [&](const std::string& why) {
    report.Text("The l1 path is left out: " + why + ".\n\n");
    report.results()["irl"]["l1_path_left_out"] = why;
  };
  const std::string& backend = irl.path_backend;
  switch (irl.path_outcome) {
    case StudyPathOutcome::kNotRun:
    case StudyPathOutcome::kWalked:
      break;
    case StudyPathOutcome::kTooLarge:
      return leave_out(internal::StrFormat(
          "its 13 LPs take minutes beyond %d states; `bellman irl "
          "--l1 0:2:0.25` walks it",
          StudyOptions{}.max_path_states));
    case StudyPathOutcome::kFailed:
      if (std::isnan(irl.path_failure_l1)) {
        return leave_out("its threshold on " + backend + ": " +
                         irl.path_failure);
      }
      return leave_out(internal::StrFormat("%s at l1 %s: %s", backend.c_str(),
                                           Number(irl.path_failure_l1).c_str(),
                                           irl.path_failure.c_str()));
  }
  if (irl.path_outcome != StudyPathOutcome::kWalked) return;
  nlohmann::json path = nlohmann::json::array();
  for (const IrlPathPoint& point : irl.path) {
    path.push_back({{"l1", point.l1},
                    {"objective", point.objective},
                    {"reward_l1_norm", point.reward_l1_norm}});
  }
  report.results()["irl"]["l1_threshold"] = irl.threshold.l1;
  report.results()["irl"]["l1_path"] = path;
  report.Text(internal::StrFormat(
      "The l1 weight trades the margin for sparsity: above lambda* = %s "
      "(%s), R = 0 is the only optimum.\n\n"
      "| lambda | objective | ‖R‖₁ |\n|---:|---:|---:|\n",
      Number(irl.threshold.l1).c_str(), backend.c_str()));
  for (const IrlPathPoint& point : irl.path) {
    report.Text(internal::StrFormat(
        "| %s | %s | %s |\n", Number(point.l1).c_str(),
        Number(point.objective).c_str(), Number(point.reward_l1_norm).c_str()));
  }
  report.Text("\n");
  report.Picture(
      "irl_path", "The l1 path",
      DrawCurves(
          IrlPathPicture("The l1 path of IRL (" + backend + ")", irl.path),
          report.format()));
}

void IrlSection(const Mdp& mdp, const StudyIrl& irl, Report& report) {
  report.Text(
      "## 2. Inverse reinforcement learning\n\n"
      "Ng & Russell's linear program recovers a reward R(s) under which value "
      "iteration's policy (the expert) is optimal, with |R| <= 1 and weight "
      "0.5 on ‖R‖₁ (docs/irl.md). Each LP backend solves it; re-planning on "
      "R (paid on arrival, as the course re-runs value iteration) gives a "
      "policy to compare with the expert's. |R(s)| below 1e-8 is shown as "
      "0: the simplex's round-off.\n\n");
  if (irl.backends.empty()) {
    report.Text("No LP backend is compiled in, so this section is empty.\n\n");
    return;
  }
  report.Text(
      "| backend | objective | ‖R‖₁ | states with R != 0 | expert optimal "
      "under R | agreement (exact) | agreement (within ties) |\n"
      "|---|---:|---:|---:|---|---:|---:|\n");
  nlohmann::json runs = nlohmann::json::array();
  for (const StudyIrlRun& run : irl.solved) {
    const IrlResult& result = run.result;
    const PolicyAgreement& agreement = run.replanning.course_rerun.agreement;
    report.Text(internal::StrFormat(
        "| %s | %s | %s | %s | %s | %s | %s |\n", run.backend.c_str(),
        Number(result.objective).c_str(), Number(result.reward_l1_norm).c_str(),
        Number(result.nonzeros).c_str(), result.expert_optimal ? "yes" : "no",
        Percent(agreement.exact).c_str(),
        Percent(agreement.within_ties).c_str()));
    nlohmann::json json = {
        {"backend", run.backend},
        {"objective", result.objective},
        {"reward_l1_norm", result.reward_l1_norm},
        {"nonzeros", result.nonzeros},
        {"expert_optimal", result.expert_optimal},
        {"agreement_exact_percent", 100.0 * agreement.exact},
        {"agreement_within_ties_percent", 100.0 * agreement.within_ties}};
    if (report.tabulated()) json["reward"] = ShownStates(mdp, result.reward);
    runs.push_back(std::move(json));
  }
  report.Text("\n");
  nlohmann::json failures = nlohmann::json::array();
  for (const StudyIrlRun& run : irl.failed) {
    failures.push_back(
        {{"backend", run.backend}, {"message", run.result.summary.message}});
    report.Text(run.backend +
                " did not solve it: " + run.result.summary.message + "\n\n");
  }
  report.results()["irl"] = {{"runs", runs}, {"failures", failures}};
  if (irl.solved.empty()) return;
  if (report.has_grid()) {
    for (const StudyIrlRun& run : irl.solved) {
      const Replanning& replanned = run.replanning.course_rerun;
      const GridPicture reward = IrlRewardPicture(
          "Recovered reward R(s) and the policy re-planned on it, " +
              run.backend,
          run.result.reward, replanned.plan.policy, replanned.agreement);
      report.Picture("irl_reward_" + run.backend,
                     "Recovered reward (" + run.backend + ")",
                     DrawGridPicture(mdp, reward, report.format()));
    }
  }
  // IRL optima are often not unique: each backend's reward is its own.
  for (const StudyIrlRun& run : irl.solved) {
    report.Text("The recovered reward (" + run.backend + "):\n\n");
    report.StateTable(run.result.reward);
  }
  IrlPath(irl, report);
}

void TdSection(const StudyTd& td, Report& report) {
  report.Text("## 3. TD policy evaluation\n\n");
  if (!td.skipped.empty()) {
    report.Text("Skipped: " + td.skipped + ".\n\n");
    report.results()["td"] = {{"skipped", td.skipped}};
    return;
  }
  nlohmann::json passed_over = nlohmann::json::array();
  std::string passed_over_text;
  for (const StudyTd::PassedOver& entry : td.passed_over) {
    passed_over.push_back(
        {{"features", entry.features}, {"reason", entry.reason}});
    if (!passed_over_text.empty()) passed_over_text += "; ";
    passed_over_text += entry.features + ": " + entry.reason;
  }
  nlohmann::json choice = {{"states_sampled", td.states_sampled},
                           {"passed_over", passed_over}};
  std::string features_text =
      "Tabular features (one per state) fit any model; beside them the study "
      "takes the richest polynomial of poly:3, poly:2, poly:1 whose design "
      "(its features at the " +
      internal::Counted(td.states_sampled, "state") +
      " sampled) has full column rank, so that its fit is unique. ";
  if (td.compact) {
    choice["chosen"] = td.compact->ToString();
    features_text += "Here that is " + td.compact->ToString();
    if (!passed_over_text.empty()) {
      features_text += ", after " + passed_over_text;
    }
    features_text += ".";
  } else {
    choice["chosen"] = nullptr;
    choice["reason"] = td.no_compact_reason;
    features_text += "Here " + td.no_compact_reason +
                     "; TD runs with tabular features alone.";
  }
  report.Text(
      "The optimal policy's V^π estimated from samples (s uniform over the "
      "non-terminal states, a ~ π, s' ~ P) and judged against the exact V^π. "
      "c is the largest Bellman error max_s |f(s) − (T_π f)(s)|; the course's "
      "bound says the sup error is at most c / (1 − γ). " +
      features_text +
      "\n\n"
      "| method | features | samples | sup error | ν-weighted error | c | "
      "bound c/(1−γ) | bound holds |\n"
      "|---|---|---:|---:|---:|---:|---:|---|\n");
  nlohmann::json runs = nlohmann::json::array();
  for (const StudyTdRun& run : td.runs) {
    const PredictionAssessment& assessment = run.assessment;
    report.Text(internal::StrFormat(
        "| %s | %s | %s | %s | %s | %s | %s | %s |\n", run.method.c_str(),
        run.features.c_str(), Number(run.result.samples).c_str(),
        Number(assessment.sup_error).c_str(),
        Number(assessment.nu_weighted_error).c_str(),
        Number(assessment.bellman_error).c_str(),
        Number(assessment.bound).c_str(),
        assessment.bound_holds ? "yes" : "**no**"));
    runs.push_back({{"method", run.method},
                    {"features", run.features},
                    {"samples", run.result.samples},
                    {"sup_error", assessment.sup_error},
                    {"nu_weighted_error", assessment.nu_weighted_error},
                    {"bellman_error", assessment.bellman_error},
                    {"bound", assessment.bound},
                    {"bound_holds", assessment.bound_holds}});
  }
  report.Text("\n");
  report.results()["td"] = {{"features", choice}, {"runs", runs}};

  Curve error{"online TD, tabular: sup error", {}, {}};
  Curve weighted{"online TD, tabular: ν-weighted error", {}, {}};
  nlohmann::json curve = nlohmann::json::array();
  for (const StudyTdCurvePoint& point : td.error_curve) {
    error.x.push_back(point.samples);
    error.y.push_back(point.sup_error);
    weighted.x.push_back(point.samples);
    weighted.y.push_back(point.nu_weighted_error);
    curve.push_back({{"samples", point.samples},
                     {"sup_error", point.sup_error},
                     {"nu_weighted_error", point.nu_weighted_error}});
  }
  report.results()["td"]["error_curve"] = curve;
  report.Text(
      "Online TD's error falls with the samples it sees:\n\n"
      "| samples | sup error | ν-weighted error |\n|---:|---:|---:|\n");
  for (size_t k = 0; k < error.x.size(); ++k) {
    report.Text(internal::StrFormat(
        "| %s | %s | %s |\n", Number(error.x[k]).c_str(),
        Number(error.y[k]).c_str(), Number(weighted.y[k]).c_str()));
  }
  report.Text("\n");
  CurvePicture picture;
  picture.title = "Online TD: error against samples";
  picture.x_label = "samples";
  picture.y_label = "|f − V^π|";
  picture.log_x = true;
  picture.log_y = true;
  picture.curves = {error, weighted};
  report.Picture("td_error", "Online TD error against samples",
                 DrawCurves(picture, report.format()));
}

void PolicyGradientSection(const Mdp& mdp, const StudyPolicyGradient& study,
                           Report& report) {
  const PolicyGradientOptions& options = study.options;
  report.Text(internal::StrFormat(
      "## 4. Policy gradient\n\n"
      "A softmax policy with a parameter per (s, a), horizon H = %d, "
      "undiscounted as in the course. First the three estimators of the "
      "gradient at the uniform policy (θ = 0), on the same %d episodes, "
      "against the exact gradient from the model (norm %s): reward-to-go "
      "and a baseline leave the mean alone and cut the variance.\n\n"
      "| estimator | ‖g − ∇J‖ | ‖g − ∇J‖ / ‖∇J‖ | total variance |\n"
      "|---|---:|---:|---:|\n",
      options.horizon, study.episodes,
      Number(study.exact_gradient_norm).c_str()));
  nlohmann::json estimators = nlohmann::json::array();
  for (const StudyGradientEstimate& estimate : study.estimates) {
    const std::string name = GradientEstimatorName(estimate.estimator);
    report.Text(internal::StrFormat("| %s | %s | %s | %s |\n", name.c_str(),
                                    Number(estimate.distance_to_exact).c_str(),
                                    Number(estimate.relative_distance).c_str(),
                                    Number(estimate.total_variance).c_str()));
    estimators.push_back(
        {{"estimator", name},
         {"distance_to_exact", estimate.distance_to_exact},
         {"relative_distance", NumberOrNull(estimate.relative_distance)},
         {"total_variance", estimate.total_variance}});
  }
  report.Text(study.exact_gradient_norm == 0.0
                  ? "\nThe exact gradient is 0 here (J does not depend on the "
                    "policy near the uniform one), so relative distances are "
                    "not defined.\n\n"
                  : "\n");
  report.results()["policy_gradient"] = {
      {"horizon", options.horizon},
      {"exact_gradient_norm", study.exact_gradient_norm},
      {"estimators", estimators}};

  report.Text(internal::StrFormat(
      "Then training by gradient ascent with each estimator, from the same "
      "seed (%s ascent, %d episodes a step, %d steps), against the "
      "finite-horizon optimum J* = %s (the gap J* − J, and as a share of "
      "|J*| where J* is not 0):\n\n"
      "| estimator | learned J | J* − J | gap to J* |\n|---|---:|---:|---:|\n",
      AscentName(options.ascent), options.episodes_per_step, options.iterations,
      Number(study.optimum).c_str()));
  std::vector<LearningRun> runs;
  nlohmann::json training = nlohmann::json::array();
  for (const StudyTraining& run : study.training) {
    const std::string name = GradientEstimatorName(run.estimator);
    runs.push_back({name, &run.result});
    report.Text(internal::StrFormat("| %s | %s | %s | %s |\n", name.c_str(),
                                    Number(run.result.exact_objective).c_str(),
                                    Number(run.gap).c_str(),
                                    Percent(run.relative_gap).c_str()));
    training.push_back(
        {{"estimator", name},
         {"learned_objective", run.result.exact_objective},
         {"gap", run.gap},
         {"gap_percent", NumberOrNull(100.0 * run.relative_gap)}});
  }
  report.Text(
      "\nThe estimators differ in their noise alone, so the ones with less "
      "variance climb more steadily.\n\n");
  report.results()["policy_gradient"]["optimum"] = study.optimum;
  report.results()["policy_gradient"]["training"] = training;
  report.Picture(
      "pg_learning", "Policy-gradient learning curves",
      DrawCurves(
          LearningCurvePicture("Policy gradient: the gap to the optimum during "
                               "training, by estimator",
                               runs, study.optimum),
          report.format()));
  if (report.has_grid()) {
    const DeterministicPolicy greedy =
        MostLikelyActions(study.training.back().result.policy);
    GridPicture learned_policy;
    learned_policy.title =
        "The most likely actions of the policy learned with " +
        runs.back().name;
    learned_policy.policy = &greedy;
    report.Picture("pg_policy", "The learned policy",
                   DrawGridPicture(mdp, learned_policy, report.format()));
  }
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
      internal::XmlEscaped(title) +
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

// The folder --out names, checked before any work: a Bellman report there is
// replaced; anything else is refused. The report is made beside it and put in
// its place at the end (PendingFolder), so an error or Ctrl-C leaves no
// half-written report.
fs::path CheckedReportTarget(const std::string& out) {
  fs::path target = fs::path(out).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();  // "rep/"
  const std::string name = target.filename().string();
  if (name.empty() || name == "." || name == "..") {
    throw InvalidInput("--out '" + out +
                       "' names no folder of its own; give the report a "
                       "folder name, e.g. --out bellman-report");
  }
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
    throw InvalidInput(parent.string() + ": no such folder to put " + name +
                       " in");
  }
  return target;
}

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
  const fs::path target = CheckedReportTarget(out);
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

  Report report(folder, mdp,
                pictures == "png" ? PictureFormat::kPng : PictureFormat::kSvg);
  report.Text(internal::StrFormat(
      "# Bellman report: %s\n\n%d states, %d actions, discount %s.\n\n",
      MarkdownEscaped(model->name).c_str(), mdp.num_shown_states(),
      mdp.num_actions(), Number(gamma).c_str()));
  report.results()["model"] = ModelJson(*model);
  report.results()["gamma"] = gamma;
  PlanningSection(mdp, study.planning, report);
  IrlSection(mdp, study.irl, report);
  TdSection(study.td, report);
  PolicyGradientSection(mdp, study.policy_gradient, report);
  folder.Write("report.md", report.markdown());
  folder.Write("report.html", MarkdownToHtml(report.markdown(),
                                             "Bellman report: " + model->name));
  folder.Write("results.json", report.results().dump(2) + "\n");
  // As with every command's outputs: standard output before the renaming,
  // so that a closed pipe leaves the previous report.
  where.Set("-", "wrote " + (target / "report.html").string() + "\n");
  where.Write();
  folder.Keep();
  return kExitOk;
}

}  // namespace bellman
