#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <string>
#include <vector>

#include "bellman/tests/cli_fixture.h"
#include "bellman/tests/svg_points.h"

// --plot on solve and irl, and the progress lines of solve, evaluate and irl.
namespace bellman {
namespace {

using ::bellman::testing::SvgPoints;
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

// The course's lake from a JSON "grid": for each state and action, the
// outcomes (s', p): the intended move 0.5, each perpendicular one 0.25, a move
// into a wall stays put; G is terminal. Written here from the course text,
// sharing no code with worlds/.
struct TestLake {
  int rows = 0;
  int cols = 0;
  std::string cells;  // row-major
  std::vector<std::array<std::vector<std::pair<int, double>>, 4>> outcomes;
};
TestLake LakeOfGrid(const nlohmann::json& grid) {
  TestLake lake;
  lake.rows = grid["rows"].get<int>();
  lake.cols = grid["cols"].get<int>();
  for (const auto& row : grid["cells"]) lake.cells += row.get<std::string>();
  const int moves[4][2] = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}};  // row, col
  lake.outcomes.resize(lake.cells.size());
  for (int s = 0; s < static_cast<int>(lake.cells.size()); ++s) {
    for (int a = 0; a < 4; ++a) {
      for (const auto& [direction, p] :
           {std::pair{a, 0.5}, std::pair{(a + 3) % 4, 0.25},
            std::pair{(a + 1) % 4, 0.25}}) {
        const int row = s / lake.cols + moves[direction][0];
        const int col = s % lake.cols + moves[direction][1];
        const bool inside =
            row >= 0 && row < lake.rows && col >= 0 && col < lake.cols;
        lake.outcomes[s][a].push_back({inside ? row * lake.cols + col : s, p});
      }
    }
  }
  return lake;
}

// The actions within `tolerance` of the best Q(s, .) when R(s') is paid on
// arrival (the course's re-run), by value iteration run until the values
// stop changing beyond 1e-14.
std::vector<std::vector<int>> TiedActions(const TestLake& lake,
                                          const std::vector<double>& reward,
                                          double gamma, double tolerance) {
  const int n = static_cast<int>(lake.cells.size());
  const auto q = [&](const std::vector<double>& v, int s, int a) {
    double sum = 0.0;
    for (const auto& [next, p] : lake.outcomes[s][a]) {
      sum += p * (reward[next] + gamma * v[next]);
    }
    return sum;
  };
  std::vector<double> v(n, 0.0);
  for (double change = 1.0; change > 1e-14;) {
    change = 0.0;
    std::vector<double> next(n, 0.0);
    for (int s = 0; s < n; ++s) {
      if (lake.cells[s] == 'G') continue;
      next[s] = q(v, s, 0);
      for (int a = 1; a < 4; ++a) next[s] = std::max(next[s], q(v, s, a));
      change = std::max(change, std::abs(next[s] - v[s]));
    }
    v = std::move(next);
  }
  std::vector<std::vector<int>> tied(n);
  for (int s = 0; s < n; ++s) {
    if (lake.cells[s] == 'G') continue;
    double best = q(v, s, 0);
    for (int a = 1; a < 4; ++a) best = std::max(best, q(v, s, a));
    for (int a = 0; a < 4; ++a) {
      if (q(v, s, a) >= best - tolerance) tied[s].push_back(a);
    }
  }
  return tied;
}

// The state whose cell holds the point (x, y), from the cells' rectangles.
int StateAt(const pugi::xml_document& svg, double x, double y) {
  for (const pugi::xpath_node& cell :
       svg.select_nodes("/svg/rect[@class='cell']")) {
    const pugi::xml_node node = cell.node();
    const double left = node.attribute("x").as_double();
    const double top = node.attribute("y").as_double();
    const double size = node.attribute("width").as_double();
    if (x >= left && x < left + size && y >= top && y < top + size) {
      return node.attribute("data-state").as_int();
    }
  }
  return -1;
}

// irl --plot on the 4x4 lake and on a random 12x12 one: the recovered reward
// on a signed scale (R = 0, and the round-off the text shows as 0, in RdBu's
// middle #f7f7f7; R > 0 blue, R < 0 red, darker for larger |R| on either
// side); exactly one arrow per non-terminal cell, pointing the re-planned
// policy's way; and a frame on exactly the states where the expert's action
// is not among the best under R (so the re-planned one beats it), from an
// independent value iteration over the JSON's reward and map, as many as the
// JSON's agreement within ties leaves.
TEST_F(CliTest, IrlPlotsTheRewardAndFramesTheDisagreements) {
  const std::filesystem::path map = dir_ / "lake.txt";
  ASSERT_EQ(
      Run("map --random-size 12 --map-seed 5 -o " + map.string()).exit_code, 0);
  for (const std::string& lake :
       {std::string("--world frozenlake4x4"), "--map " + map.string()}) {
    SCOPED_TRACE(lake);
    const std::filesystem::path plot = dir_ / "r.svg";
    const CommandResult result =
        Run("irl " + lake + " --format json --plot " + plot.string());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const nlohmann::json json = nlohmann::json::parse(result.out);
    pugi::xml_document svg;
    ASSERT_TRUE(svg.load_file(plot.c_str()));
    const TestLake test_lake = LakeOfGrid(json["grid"]);
    const int num_states = static_cast<int>(test_lake.cells.size());
    const auto reward = json["reward"].get<std::vector<double>>();
    const double tolerance = json["tolerance"].get<double>();
    const double rmax = json["rmax"].get<double>();

    // Colours.
    std::vector<std::string> fill(num_states);
    for (const pugi::xpath_node& cell :
         svg.select_nodes("/svg/rect[@class='cell']")) {
      fill.at(cell.node().attribute("data-state").as_int()) =
          cell.node().attribute("fill").as_string();
    }
    const auto channels = [](const std::string& hex) {
      unsigned r = 0, g = 0, b = 0;
      std::sscanf(hex.c_str(), "#%02x%02x%02x", &r, &g, &b);
      return std::array<double, 3>{double(r), double(g), double(b)};
    };
    const auto luminance = [&](int s) {
      const auto c = channels(fill[s]);
      return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    };
    double largest = 0.0;
    for (const double r : reward) largest = std::max(largest, std::abs(r));
    // 1e-2 of the range is beyond the 8-bit channels' rounding.
    const double resolved = 1e-2 * largest;
    int positive = 0;
    int negative = 0;
    for (int s = 0; s < num_states; ++s) {
      const auto c = channels(fill[s]);
      if (std::abs(reward[s]) <= tolerance * rmax) {
        EXPECT_EQ(fill[s], "#f7f7f7") << s;
      } else if (reward[s] > resolved) {
        ++positive;
        EXPECT_GT(c[2], c[0]) << s;
      } else if (reward[s] < -resolved) {
        ++negative;
        EXPECT_GT(c[0], c[2]) << s;
      }
      for (int t = 0; t < num_states; ++t) {
        if (reward[s] * reward[t] > 0 &&
            std::abs(reward[s]) > std::abs(reward[t]) + resolved) {
          EXPECT_LT(luminance(s), luminance(t)) << s << " " << t;
        }
      }
    }
    EXPECT_GT(positive, 0);
    EXPECT_GT(negative, 0);

    // One arrow per non-terminal cell, the re-planned policy's: its tip (the
    // fourth point) lies from the cell's centre in the action's direction.
    const auto replanned = json["replanned_policy"].get<std::vector<int>>();
    const auto expert = json["expert_policy"].get<std::vector<int>>();
    std::vector<int> arrows(num_states, 0);
    for (const pugi::xpath_node& arrow :
         svg.select_nodes("/svg/polygon[@class='arrow']")) {
      const auto points = SvgPoints(arrow.node());
      ASSERT_EQ(points.size(), 7u);
      const auto [tail_x, tail_y] = points[0];
      const auto [tip_x, tip_y] = points[3];
      const int s = StateAt(svg, (tail_x + tip_x) / 2, (tail_y + tip_y) / 2);
      ASSERT_GE(s, 0);
      ++arrows[s];
      const double dx = tip_x - (tail_x + points[6].first) / 2;
      const double dy = tip_y - (tail_y + points[6].second) / 2;
      const int direction =
          std::abs(dx) > std::abs(dy) ? (dx < 0 ? 0 : 2) : (dy > 0 ? 1 : 3);
      EXPECT_EQ(direction, replanned[s]) << s;
    }
    int non_terminal = 0;
    for (int s = 0; s < num_states; ++s) {
      const bool terminal = test_lake.cells[s] == 'G';
      non_terminal += !terminal;
      EXPECT_EQ(arrows[s], terminal ? 0 : 1) << s;
    }

    // Frames.
    const std::vector<std::vector<int>> tied =
        TiedActions(test_lake, reward, json["gamma"].get<double>(), tolerance);
    std::vector<int> expected;
    for (int s = 0; s < num_states; ++s) {
      if (test_lake.cells[s] != 'G' && std::find(tied[s].begin(), tied[s].end(),
                                                 expert[s]) == tied[s].end()) {
        expected.push_back(s);
      }
    }
    std::vector<int> framed;
    for (const pugi::xpath_node& frame :
         svg.select_nodes("/svg/rect[@class='framed']")) {
      const pugi::xml_node node = frame.node();
      framed.push_back(StateAt(svg,
                               node.attribute("x").as_double() +
                                   node.attribute("width").as_double() / 2,
                               node.attribute("y").as_double() +
                                   node.attribute("height").as_double() / 2));
    }
    std::sort(framed.begin(), framed.end());
    EXPECT_EQ(framed, expected);
    EXPECT_FALSE(framed.empty());
    const double within_ties =
        json["agreement"]["course_rerun"]["within_ties"].get<double>();
    EXPECT_EQ(static_cast<double>(framed.size()),
              std::round((1.0 - within_ties) * non_terminal));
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

// pg --plot draws the gap J* - J on a log axis: every point with an exact J
// in the JSON is on the curve at height log10(J* - J), read back through the
// axis' decade labels ("1e-2" and so on), or a triangle on the bottom edge
// if the gap is <= 0; none is left out.
TEST_F(CliTest, PgPlotsTheGapToTheOptimum) {
  const std::filesystem::path plot = dir_ / "gap.svg";
  const CommandResult result = Run(
      "pg --world frozenlake4x4 --horizon 20 --iterations 200 --episodes 10 "
      "--exact-every 10 --format json --plot " +
      plot.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = nlohmann::json::parse(result.out);
  const double optimum = json["optimum"].get<double>();
  std::vector<double> gaps;
  int at_or_below_zero = 0;
  for (const auto& point : json["learning_curve"]) {
    if (point["exact_objective"].is_null()) continue;
    const double gap = optimum - point["exact_objective"].get<double>();
    if (gap > 0.0) {
      gaps.push_back(gap);
    } else {
      ++at_or_below_zero;
    }
  }
  ASSERT_EQ(gaps.size() + at_or_below_zero, 21u);
  pugi::xml_document svg;
  ASSERT_TRUE(svg.load_file(plot.c_str()));
  // Each decade label is centred 4 px below its tick.
  std::vector<std::pair<double, double>> decades;  // (log10 value, pixel y)
  for (const pugi::xpath_node& label :
       svg.select_nodes("/svg/text[@text-anchor='end']")) {
    const std::string text = label.node().child_value();
    ASSERT_EQ(text.substr(0, 2), "1e") << text;
    decades.emplace_back(std::stod(text.substr(2)),
                         label.node().attribute("y").as_double() - 4.0);
  }
  ASSERT_GE(decades.size(), 2u);
  const double pixels_per_decade =
      (decades.front().second - decades.back().second) /
      (decades.back().first - decades.front().first);
  const pugi::xpath_node_set curves =
      svg.select_nodes("/svg/polyline[@class='curve']");
  ASSERT_EQ(curves.size(), 1u);
  const auto points = SvgPoints(curves[0].node());
  ASSERT_EQ(points.size(), gaps.size());
  for (size_t i = 0; i < gaps.size(); ++i) {
    // The SVG writes 6 significant digits: 1e-3 px here.
    EXPECT_NEAR(
        points[i].second,
        decades.front().second -
            (std::log10(gaps[i]) - decades.front().first) * pixels_per_decade,
        2e-3)
        << i;
  }
  EXPECT_EQ(svg.select_nodes("/svg/polygon[@class='at-or-below-zero']").size(),
            static_cast<size_t>(at_or_below_zero));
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
