#include <cmath>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <string>
#include <vector>

#include "tests/cli_fixture.h"

// --plot on solve and irl, and the progress lines of solve, evaluate and irl.
namespace bellman {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// The fill of each <rect class="cell">, by state, as relative luminance.
std::vector<double> CellLuminance(const pugi::xml_document& svg) {
  std::vector<double> luminance;
  for (const pugi::xpath_node& cell :
       svg.select_nodes("/svg/rect[@class='cell']")) {
    const int s = cell.node().attribute("data-state").as_int();
    unsigned r = 0, g = 0, b = 0;
    std::sscanf(cell.node().attribute("fill").as_string(), "#%02x%02x%02x", &r,
                &g, &b);
    if (luminance.size() <= static_cast<size_t>(s)) luminance.resize(s + 1);
    luminance[s] = 0.2126 * r + 0.7152 * g + 0.0722 * b;
  }
  return luminance;
}

// Brighter cells have larger values, for every pair of states whose values
// differ by more than the colour map's resolution (8-bit channels: 1/256 of
// the range, so 1e-2 of it is safely resolved).
void ExpectBrightnessFollows(const std::vector<double>& values,
                             const std::vector<double>& luminance) {
  ASSERT_EQ(values.size(), luminance.size());
  const auto [low, high] = std::minmax_element(values.begin(), values.end());
  const double resolved = 1e-2 * (*high - *low);
  for (size_t s = 0; s < values.size(); ++s) {
    for (size_t t = 0; t < values.size(); ++t) {
      if (values[s] > values[t] + resolved) {
        EXPECT_GT(luminance[s], luminance[t]) << s << " " << t;
      }
    }
  }
}

// solve --plot: one cell per state coloured in the order of V, one arrow per
// non-terminal state (the 4x4 lake's goal is its only terminal state), and
// the same answer on stdout as without the picture.
TEST_F(CliTest, SolvePlotsTheValuesAndThePolicy) {
  const std::filesystem::path plot = dir_ / "v.svg";
  const CommandResult result =
      Run("solve --world frozenlake4x4 --format json --plot " + plot.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.out, Run("solve --world frozenlake4x4 --format json").out);
  const nlohmann::json json = nlohmann::json::parse(result.out);
  pugi::xml_document svg;
  ASSERT_TRUE(svg.load_file(plot.c_str()));
  EXPECT_EQ(svg.select_nodes("/svg/rect[@class='cell']").size(), 16u);
  EXPECT_EQ(svg.select_nodes("/svg/polygon[@class='arrow']").size(), 15u);
  ExpectBrightnessFollows(json["values"].get<std::vector<double>>(),
                          CellLuminance(svg));
  const CommandResult png = Run("solve --plot " + (dir_ / "v.png").string());
  ASSERT_EQ(png.exit_code, 0) << png.err;
  EXPECT_EQ(ReadFile(dir_ / "v.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
}

// evaluate --plot draws the evaluated policy's arrows when it has one action
// per state, and none for the uniform policy.
TEST_F(CliTest, EvaluatePlotsArrowsOfADeterministicPolicyOnly) {
  const std::filesystem::path plot = dir_ / "f.svg";
  for (const auto& [kind, arrows] :
       {std::pair{"optimal", 15u}, std::pair{"uniform", 0u}}) {
    SCOPED_TRACE(kind);
    const CommandResult result =
        Run(std::string("evaluate --world frozenlake4x4 --method exact "
                        "--policy-kind ") +
            kind + " --plot " + plot.string());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    pugi::xml_document svg;
    ASSERT_TRUE(svg.load_file(plot.c_str()));
    EXPECT_EQ(svg.select_nodes("/svg/rect[@class='cell']").size(), 16u);
    EXPECT_EQ(svg.select_nodes("/svg/polygon[@class='arrow']").size(), arrows);
  }
}

// A picture the command cannot draw is refused before any work, with no file
// left behind.
TEST_F(CliTest, SolveAndIrlRefusePlotsTheyCannotDraw) {
  const std::filesystem::path plot = dir_ / "v.svg";
  ExpectFailure(
      "solve --mdp " + JsonDataFile("chain2.json") + " --plot " + plot.string(),
      1,
      "--plot draws grid pictures, and " + JsonDataFile("chain2.json") +
          " has no grid");
  ExpectFailure(
      "irl --mdp " + JsonDataFile("chain2.json") + " --plot " + plot.string(),
      1, "has no grid");
  ExpectFailure("solve --plot " + (dir_ / "v.bmp").string(), 1,
                "a picture file must end in .png or .svg");
  ExpectFailure("irl --plot " + (dir_ / "r").string(), 1,
                "a picture file must end in .png or .svg");
  EXPECT_FALSE(std::filesystem::exists(plot));
  // A path is a plot of numbers, which any model has.
  const CommandResult path = Run("irl --mdp " + JsonDataFile("chain2.json") +
                                 " --l1 0,0.5 --plot " + plot.string());
  ASSERT_EQ(path.exit_code, 0) << path.err;
  EXPECT_TRUE(std::filesystem::exists(plot));
}

// irl --plot: the recovered reward as the cells' colour (brighter is larger),
// the re-planned policy's arrows, and a frame on each state where it really
// differs from the expert: as many as the agreement within ties leaves, and
// only where the two actions differ.
TEST_F(CliTest, IrlPlotsTheRewardAndFramesTheDisagreements) {
  const std::filesystem::path plot = dir_ / "r.svg";
  const CommandResult result =
      Run("irl --world frozenlake4x4 --format json --plot " + plot.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = nlohmann::json::parse(result.out);
  pugi::xml_document svg;
  ASSERT_TRUE(svg.load_file(plot.c_str()));
  EXPECT_EQ(svg.select_nodes("/svg/polygon[@class='arrow']").size(), 15u);
  ExpectBrightnessFollows(json["reward"].get<std::vector<double>>(),
                          CellLuminance(svg));
  const auto expert = json["expert_policy"].get<std::vector<int>>();
  const auto replanned = json["replanned_policy"].get<std::vector<int>>();
  const double within_ties =
      json["agreement"]["course_rerun"]["within_ties"].get<double>();
  const pugi::xpath_node_set frames =
      svg.select_nodes("/svg/rect[@class='framed']");
  EXPECT_EQ(static_cast<double>(frames.size()),
            std::round((1.0 - within_ties) * 15));
  // The frames' cells, from their position among the cells'.
  std::vector<std::pair<double, double>> cell_corners(16);
  for (const pugi::xpath_node& cell :
       svg.select_nodes("/svg/rect[@class='cell']")) {
    cell_corners[cell.node().attribute("data-state").as_int()] = {
        cell.node().attribute("x").as_double(),
        cell.node().attribute("y").as_double()};
  }
  const double size = cell_corners[1].first - cell_corners[0].first;
  for (const pugi::xpath_node& frame : frames) {
    const double x = frame.node().attribute("x").as_double();
    const double y = frame.node().attribute("y").as_double();
    int state = -1;
    for (int s = 0; s < 16; ++s) {
      if (x >= cell_corners[s].first && x < cell_corners[s].first + size &&
          y >= cell_corners[s].second && y < cell_corners[s].second + size) {
        state = s;
      }
    }
    ASSERT_GE(state, 0);
    EXPECT_NE(expert[state], replanned[state]) << state;
  }
}

// With several l1 values the picture is the path: the objective and ||R||_1,
// one point per value, as the JSON lists them.
TEST_F(CliTest, IrlPlotsTheL1Path) {
  const std::filesystem::path plot = dir_ / "path.svg";
  const CommandResult result =
      Run("irl --world frozenlake4x4 --l1 0:1:0.25 "
          "--format json --plot " +
          plot.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  pugi::xml_document svg;
  ASSERT_TRUE(svg.load_file(plot.c_str()));
  const pugi::xpath_node_set curves =
      svg.select_nodes("/svg/polyline[@class='curve']");
  ASSERT_EQ(curves.size(), 2u);
  for (const pugi::xpath_node& curve : curves) {
    const std::string points = curve.node().attribute("points").as_string();
    EXPECT_EQ(std::count(points.begin(), points.end(), ','), 5) << points;
  }
}

// Long runs show a progress line on a terminal and clear it at the end; with
// --quiet, nothing. Each count's line names its unit and its detail.
TEST_F(CliTest, SolveEvaluateAndIrlShowProgressOnATerminal) {
  const std::string out =
      " --format json --output " + (dir_ / "o.json").string();
  struct Run {
    std::string args;
    std::string line;
  };
  for (const Run& run :
       {Run{"solve --world frozenlake4x4 --tolerance 1e-12",
            "\rvalue-iteration: 1 sweep, "},
        Run{"solve --world frozenlake4x4 --algorithm policy-iteration",
            "\rpolicy-iteration: 1 improvement step, "},
        Run{"evaluate --world frozenlake4x4 --samples 200000",
            "\ronline TD: 65536/200k samples (33%)"},
        Run{"evaluate --world frozenlake4x4 --method fitted-td --samples 1000",
            "projected Bellman residual"},
        Run{"irl --world frozenlake4x4 --l1 0,1", "\rIRL l1 path on "}}) {
    SCOPED_TRACE(run.args);
    const CommandResult shown = RunOnTerminal(run.args + out);
    ASSERT_EQ(shown.exit_code, 0) << shown.out;
    EXPECT_THAT(shown.out, HasSubstr("\rbuilding the model...\033[K"));
    EXPECT_THAT(shown.out, HasSubstr(run.line));
    EXPECT_EQ(shown.out.substr(shown.out.size() - 4), "\r\033[K");
    EXPECT_TRUE(nlohmann::json::parse(ReadFile(dir_ / "o.json")).is_object());
    const CommandResult quiet = RunOnTerminal(run.args + out + " --quiet");
    ASSERT_EQ(quiet.exit_code, 0) << quiet.out;
    EXPECT_EQ(quiet.out, "");
  }
}

// A signal in the middle of a long run erases the progress line, so that the
// shell's prompt starts on a clean line: what the terminal shows ends with
// the erasing sequence, and no output file is left.
TEST_F(CliTest, SigtermErasesTheProgressLine) {
  const std::string solve =
      std::string(BELLMAN_BINARY) +
      " solve --random-size 700 --gamma 0.99 --tolerance 1e-14 "
      "--max-iterations 100000 --format json --output " +
      (dir_ / "o.json").string();
  // The shell's own report of the killed job ("Terminated", printed by dash
  // on a terminal) is not the program's output, so it is sent away.
  const CommandResult shown = RunShell(
      "script -qfec '" + solve +
      " & pid=$!; sleep 3; kill -TERM $pid; wait $pid 2>/dev/null' /dev/null");
  ASSERT_GE(shown.out.size(), 4u);
  EXPECT_EQ(shown.out.substr(shown.out.size() - 4), "\r\033[K") << shown.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "o.json"));
}

}  // namespace
}  // namespace bellman
