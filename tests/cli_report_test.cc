// `bellman report`: the folder it leaves, and what it refuses.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <regex>
#include <string>

#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tests/cli_fixture.h"

namespace bellman {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Every number of results.json, printed as report.md prints numbers
// (integers in full, others to 4 significant digits: README), is somewhere in
// report.md.
void CollectNumbers(const nlohmann::json& json, std::vector<double>* numbers) {
  if (json.is_number()) numbers->push_back(json.get<double>());
  if (json.is_structured()) {
    for (const auto& item : json) CollectNumbers(item, numbers);
  }
}

// The 4x4 lake with a short policy-gradient training: every section and
// picture, in seconds even under the sanitizers (the training's default of
// 12000 steps is the benchmark's business).
constexpr char kQuickReport[] = "--world frozenlake4x4 --pg-iterations 100";

bool NoPartialFolderIn(const fs::path& folder) {
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.path().filename().string().find(".partial-") !=
        std::string::npos) {
      return false;
    }
  }
  return true;
}

class ReportTest : public CliTest {
 protected:
  CommandResult RunQuickReport(const fs::path& out,
                               const std::string& more_options = "") {
    return Run("report " + std::string(kQuickReport) + more_options +
               " --out " + out.string());
  }
};

void ExpectEveryNumberInText(const nlohmann::json& results,
                             const std::string& markdown,
                             size_t at_least = 100) {
  std::vector<double> numbers;
  CollectNumbers(results, &numbers);
  ASSERT_GT(numbers.size(), at_least);
  for (const double number : numbers) {
    const std::string printed =
        number == std::round(number) && std::abs(number) < 1e15
            ? internal::StrFormat("%.0f", number)
            : internal::StrFormat("%.4g", number);
    EXPECT_NE(markdown.find(printed), std::string::npos)
        << number << " of results.json is not in report.md";
  }
}

TEST_F(ReportTest, HoldsEveryNumberOfItsResults) {
  const fs::path out = dir_ / "report";
  const CommandResult result = RunQuickReport(out);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string markdown = ReadFile(out / "report.md");
  const nlohmann::json results =
      nlohmann::json::parse(ReadFile(out / "results.json"));
  ExpectEveryNumberInText(results, markdown);
  // Every picture the text links is in the folder and is a PNG.
  const std::regex link(R"(!\[[^\]]*\]\(([^)]+)\))");
  int pictures = 0;
  for (auto it = std::sregex_iterator(markdown.begin(), markdown.end(), link);
       it != std::sregex_iterator(); ++it, ++pictures) {
    const std::string png = ReadFile(out / (*it)[1].str());
    EXPECT_EQ(png.substr(0, 8), "\x89PNG\r\n\x1a\n") << (*it)[1];
  }
  EXPECT_GE(pictures, 5);
  const std::string html = ReadFile(out / "report.html");
  EXPECT_THAT(html, HasSubstr("<table>"));
  EXPECT_THAT(html, HasSubstr("<img src=\"vi_values.png\""));
  EXPECT_TRUE(NoPartialFolderIn(dir_));
}

// --pictures svg: the same pictures as SVG, each linked and parsing as XML,
// the grid pictures with one cell element per state.
TEST_F(ReportTest, DrawsSvgPicturesOnRequest) {
  const fs::path out = dir_ / "report";
  const CommandResult result = RunQuickReport(out, " --pictures svg");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string markdown = ReadFile(out / "report.md");
  const std::regex link(R"(!\[[^\]]*\]\(([^)]+)\))");
  int pictures = 0;
  for (auto it = std::sregex_iterator(markdown.begin(), markdown.end(), link);
       it != std::sregex_iterator(); ++it, ++pictures) {
    const fs::path file = out / (*it)[1].str();
    EXPECT_EQ(file.extension(), ".svg");
    pugi::xml_document svg;
    ASSERT_TRUE(svg.load_file(file.c_str())) << file;
    const size_t cells = svg.select_nodes("/svg/rect[@class='cell']").size();
    EXPECT_TRUE(cells == 0 || cells == 16) << file;
  }
  EXPECT_GE(pictures, 5);
  EXPECT_FALSE(fs::exists(out / "vi_values.png"));
  pugi::xml_document values;
  ASSERT_TRUE(values.load_file((out / "vi_values.svg").c_str()));
  EXPECT_EQ(values.select_nodes("/svg/rect[@class='cell']").size(), 16u);
}

// The width and height of a PNG, from its IHDR chunk (bytes 16 to 23, big
// endian).
std::pair<int, int> PngSize(const std::string& png) {
  const auto word = [&](size_t at) {
    return static_cast<int>(static_cast<unsigned char>(png[at]) << 24 |
                            static_cast<unsigned char>(png[at + 1]) << 16 |
                            static_cast<unsigned char>(png[at + 2]) << 8 |
                            static_cast<unsigned char>(png[at + 3]));
  };
  return png.size() < 24 ? std::pair{0, 0} : std::pair{word(16), word(20)};
}

// The page opens in a real browser: headless Chromium (Debian's, installed by
// scripts/setup.sh) loads report.html, its DOM has every table and picture,
// and it takes a screenshot of it, kept beside the report.
TEST_F(ReportTest, OpensInHeadlessChromium) {
  const char* kChromium = "/usr/bin/chromium";
  if (!fs::exists(kChromium)) GTEST_SKIP() << kChromium << " is not installed";
  const fs::path out = dir_ / "report";
  ASSERT_EQ(RunQuickReport(out).exit_code, 0);
  // The flags a sandboxed machine without a network and a display needs
  // (no D-Bus, no GPU, no background requests), and a fresh profile.
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update "
      "--disable-sync --user-data-dir=" +
      (dir_ / "profile").string() + " ";
  const fs::path page = out / "report.html";
  const fs::path dom = dir_ / "dom.html";
  ASSERT_EQ(std::system((kChromium + flags + "--dump-dom file://" +
                         page.string() + " >" + dom.string() + " 2>/dev/null")
                            .c_str()),
            0);
  const std::string loaded = ReadFile(dom);
  const std::string markdown = ReadFile(out / "report.md");
  const auto count = [](const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t at = text.find(what); at != std::string::npos;
         at = text.find(what, at + 1)) {
      ++n;
    }
    return n;
  };
  EXPECT_EQ(count(loaded, "<img "), count(markdown, "!["));
  EXPECT_EQ(count(loaded, "<table>"), count(markdown, "\n|---"));
  const fs::path screenshot = out / "screenshot.png";
  ASSERT_EQ(std::system((kChromium + flags +
                         "--window-size=1000,3000 "
                         "--screenshot=" +
                         screenshot.string() + " file://" + page.string() +
                         " >/dev/null 2>&1")
                            .c_str()),
            0);
  EXPECT_EQ(PngSize(ReadFile(screenshot)), (std::pair{1000, 3000}));
}

TEST_F(ReportTest, RerunReproducesItsNumbersAndReplacesTheFolder) {
  const fs::path out = dir_ / "report";
  ASSERT_EQ(RunQuickReport(out).exit_code, 0);
  const std::string first = ReadFile(out / "results.json");
  ASSERT_EQ(RunQuickReport(out).exit_code, 0);
  EXPECT_EQ(ReadFile(out / "results.json"), first);
  EXPECT_TRUE(NoPartialFolderIn(dir_));
}

// A signal in the middle of a report (once its first picture is written,
// with a training long enough to be cut short) ends it as the signal does,
// with the previous report left as it was and no partial folder. SIGTERM:
// the shell starts its background jobs with SIGINT ignored, and an ignored
// signal stays ignored (tools/process/atomic_file.h); the handler is the same.
// A staging folder that a report killed outright left, over a minute old and
// locked by no process, is removed by the next report.
TEST_F(ReportTest, InterruptedLeavesThePreviousReport) {
  const fs::path out = dir_ / "report";
  ASSERT_EQ(RunQuickReport(out).exit_code, 0);
  const std::string before = ReadFile(out / "results.json");
  const fs::path abandoned = dir_ / ".report.partial-killed";
  fs::create_directories(abandoned);
  fs::last_write_time(
      abandoned, fs::file_time_type::clock::now() - std::chrono::minutes(5));
  const std::string report = std::string(BELLMAN_BINARY) +
                             " report --world frozenlake4x4 "
                             "--pg-iterations 1000000 --out " +
                             out.string();
  const CommandResult interrupted =
      TerminateOnceExists(report, ".report.partial-*/vi_values.png");
  EXPECT_EQ(interrupted.out, "143\n") << interrupted.err;
  EXPECT_EQ(ReadFile(out / "results.json"), before);
  EXPECT_TRUE(NoPartialFolderIn(dir_));
}

// A lake of the family below: its map and the options it is tried with.
struct SmallLake {
  int rows = 0;
  int cols = 0;
  std::string map;  // rows of S F H G, one per line
  bool holes_terminal = false;
  double success_probability = 0.5;
  double gamma = 0.9;

  std::string LakeOptions() const {
    return internal::StrFormat(" --success-probability %.17g --gamma %.17g%s",
                               success_probability, gamma,
                               holes_terminal ? " --holes-terminal" : "");
  }
  bool Terminal(int s) const {
    const char kind = map[s / cols * (cols + 1) + s % cols];
    return kind == 'G' || (holes_terminal && kind == 'H');
  }
};

// Every size from 1x2 to 5x5, each with two hole patterns (a seeded random one
// with p = 1/2, then alternately none and every cell but S and G), S and G on
// seeded cells (so S sits next to G, and G is cut off by terminal holes, on
// some); holes terminal or not, success probabilities 0.5, 1 and 1/3 and
// gamma 0.9, 0 and 0.99 in turn.
std::vector<SmallLake> SmallLakes() {
  std::vector<SmallLake> lakes;
  Rng rng(11);
  const auto cell = [&rng](int cells) {
    return std::min(cells - 1, static_cast<int>(UniformDouble(rng) * cells));
  };
  for (int rows = 1; rows <= 5; ++rows) {
    for (int cols = 1; cols <= 5; ++cols) {
      if (rows * cols < 2) continue;
      for (int pattern = 0; pattern < 2; ++pattern) {
        const int k = static_cast<int>(lakes.size());
        std::string cells(rows * cols, 'F');
        for (char& kind : cells) {
          const bool hole =
              pattern == 0 ? UniformDouble(rng) < 0.5 : k % 4 == 3;
          kind = hole ? 'H' : 'F';
        }
        const int start = cell(rows * cols);
        int goal = cell(rows * cols - 1);
        if (goal >= start) ++goal;
        cells[start] = 'S';
        cells[goal] = 'G';
        SmallLake lake;
        lake.rows = rows;
        lake.cols = cols;
        for (int row = 0; row < rows; ++row) {
          lake.map += cells.substr(row * cols, cols) + "\n";
        }
        lake.holes_terminal = (k + k / 2) % 2 == 1;
        lake.success_probability = std::array{0.5, 1.0, 1.0 / 3.0}[k % 3];
        lake.gamma = std::array{0.9, 0.0, 0.99}[k / 3 % 3];
        lakes.push_back(std::move(lake));
      }
    }
  }
  return lakes;
}

// The rank over the integers modulo the prime 2^31 - 1 of a small integer
// matrix, by Gaussian elimination: the exact rank unless the prime divides a
// minor, which entries of at most 64 in a 25 x 10 matrix make vanishingly rare
// (and the family is fixed, so a pass is a pass for good).
int RankModPrime(std::vector<std::vector<int64_t>> m) {
  constexpr int64_t kPrime = 2147483647;
  const auto power = [](int64_t base, int64_t exponent) {
    int64_t result = 1;
    for (base %= kPrime; exponent > 0; exponent >>= 1) {
      if (exponent & 1) result = result * base % kPrime;
      base = base * base % kPrime;
    }
    return result;
  };
  for (auto& row : m) {
    for (int64_t& value : row) value = (value % kPrime + kPrime) % kPrime;
  }
  int rank = 0;
  const size_t columns = m.empty() ? 0 : m[0].size();
  for (size_t col = 0; col < columns && rank < static_cast<int>(m.size());
       ++col) {
    size_t pivot = rank;
    while (pivot < m.size() && m[pivot][col] == 0) ++pivot;
    if (pivot == m.size()) continue;
    std::swap(m[pivot], m[rank]);
    const int64_t inverse = power(m[rank][col], kPrime - 2);
    for (size_t i = 0; i < m.size(); ++i) {
      if (i == static_cast<size_t>(rank) || m[i][col] == 0) continue;
      const int64_t factor = m[i][col] * inverse % kPrime;
      for (size_t j = col; j < columns; ++j) {
        m[i][j] = ((m[i][j] - factor * m[rank][j]) % kPrime + kPrime) % kPrime;
      }
    }
    ++rank;
  }
  return rank;
}

// Whether poly:degree has a design of full rank over the lake's non-terminal
// cells, computed apart from the program: with X = 2 row - (rows - 1) and
// Y = 2 col - (cols - 1), positive multiples of the scaled coordinates x and
// y, the monomials X^i Y^j (i + j <= degree; only Y on a single row, only X
// on a single column) have the features' zeros and rank. Columns that are 0
// on every such cell do not count (LSTD leaves them out).
bool PolynomialFits(const SmallLake& lake, int degree) {
  std::vector<std::vector<int64_t>> design;
  for (int s = 0; s < lake.rows * lake.cols; ++s) {
    if (lake.Terminal(s)) continue;
    const int64_t x = 2 * (s / lake.cols) - (lake.rows - 1);
    const int64_t y = 2 * (s % lake.cols) - (lake.cols - 1);
    std::vector<int64_t> row;
    for (int i = 0; i <= (lake.rows > 1 ? degree : 0); ++i) {
      for (int j = 0; j <= (lake.cols > 1 ? degree - i : 0); ++j) {
        int64_t monomial = 1;
        for (int k = 0; k < i; ++k) monomial *= x;
        for (int k = 0; k < j; ++k) monomial *= y;
        row.push_back(monomial);
      }
    }
    design.push_back(std::move(row));
  }
  int touched = 0;
  for (size_t j = 0; j < design[0].size(); ++j) {
    touched += std::any_of(design.begin(), design.end(),
                           [j](const auto& row) { return row[j] != 0; });
  }
  return RankModPrime(design) == touched;
}

// The report works on every small lake `solve` accepts, and what it says
// holds up: its values are solve's, the polynomial it chose for TD is the
// richest one whose design has full rank by an exact count of its own (and
// the passed-over ones are not), TD's sup error is within the course's bound
// c/(1 - gamma), no policy trained beats the finite-horizon optimum, every LP
// backend either solved IRL with the expert optimal under R or is listed with
// its failure, and every number of results.json is in the text.
TEST_F(ReportTest, WorksOnEverySmallLake) {
  const std::vector<SmallLake> lakes = SmallLakes();
  const CommandResult backends = Run("backends");
  const int num_backends = static_cast<int>(
      std::count(backends.out.begin(), backends.out.end(), '\n'));
  int no_polynomial = 0;
  for (size_t k = 0; k < lakes.size(); ++k) {
    const SmallLake& lake = lakes[k];
    SCOPED_TRACE(lake.map + lake.LakeOptions());
    const fs::path map = Write(internal::StrFormat("lake%zu.txt", k), lake.map);
    const fs::path out = dir_ / internal::StrFormat("report%zu", k);
    const CommandResult result =
        Run("report --map " + map.string() + lake.LakeOptions() +
            " --pg-iterations 10 --pictures svg --quiet --out " + out.string());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const nlohmann::json results =
        nlohmann::json::parse(ReadFile(out / "results.json"));
    const CommandResult solve =
        Run("solve --format json --map " + map.string() + lake.LakeOptions());
    ASSERT_EQ(solve.exit_code, 0) << solve.err;
    EXPECT_EQ(results["planning"]["vi_values"],
              nlohmann::json::parse(solve.out)["values"]);

    int non_terminal = 0;
    for (int s = 0; s < lake.rows * lake.cols; ++s) {
      non_terminal += !lake.Terminal(s);
    }
    // 200000 uniform samples miss none of at most 24 states.
    const nlohmann::json& features = results["td"]["features"];
    EXPECT_EQ(features["states_sampled"], non_terminal);
    int richest = 0;
    for (int degree = 3; degree >= 1 && richest == 0; --degree) {
      if (PolynomialFits(lake, degree)) richest = degree;
    }
    if (richest > 0) {
      EXPECT_EQ(features["chosen"], internal::StrFormat("poly:%d", richest));
      EXPECT_EQ(features["passed_over"].size(), 3u - richest);
    } else {
      ++no_polynomial;
      EXPECT_TRUE(features["chosen"].is_null());
      EXPECT_THAT(features["reason"].get<std::string>(),
                  HasSubstr("no polynomial fits"));
      EXPECT_EQ(features["passed_over"].size(), 3u);
    }
    for (const nlohmann::json& run : results["td"]["runs"]) {
      EXPECT_TRUE(run["bound_holds"].get<bool>()) << run.dump();
      EXPECT_LE(run["sup_error"].get<double>(), run["bound"].get<double>());
    }
    EXPECT_EQ(results["td"]["runs"].size(), richest > 0 ? 6u : 3u);

    const nlohmann::json& pg = results["policy_gradient"];
    const double optimum = pg["optimum"].get<double>();
    for (const nlohmann::json& run : pg["training"]) {
      // J of any policy is at most J*, up to the rounding of two sums of
      // at most 100 steps.
      EXPECT_LE(run["learned_objective"].get<double>(),
                optimum + 1e-12 * std::max(1.0, std::abs(optimum)));
    }

    const nlohmann::json& irl = results["irl"];
    EXPECT_EQ(irl["runs"].size() + irl["failures"].size(),
              static_cast<size_t>(num_backends));
    for (const nlohmann::json& run : irl["runs"]) {
      EXPECT_TRUE(run["expert_optimal"].get<bool>()) << run.dump();
    }
    ExpectEveryNumberInText(results, ReadFile(out / "report.md"), 20);
  }
  // The family reaches lakes where no polynomial fits.
  EXPECT_GT(no_polynomial, 0);
}

// A model whose file name and state names hold HTML's and Markdown's own
// characters: the page's <title> carries the name as entities, and the text
// shows every name as itself (no element, no emphasis, no extra table cell).
TEST_F(ReportTest, EscapesNamesInTheTitleAndTheText) {
  const fs::path model = Write("a<b>&\"c.json", R"({
  "states": 3,
  "actions": 2,
  "transitions": [
    [0, 0, 1, 0.5, 0.0], [0, 0, 2, 0.5, 1.0], [1, 0, 2, 1.0, 1.0],
    [0, 1, 0, 1.0, 0.0], [1, 1, 0, 1.0, 0.0]
  ],
  "terminal": [2],
  "start": [1.0, 0.0, 0.0],
  "state_names": ["x|y", "<i>n</i>", "*g*"]
})");
  const fs::path out = dir_ / "report";
  const CommandResult result =
      Run("report --mdp '" + model.string() + "' --pg-iterations 10 --out " +
          out.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string html = ReadFile(out / "report.html");
  // Written out by hand, not by the code under test.
  const std::string folder = dir_.string();
  const std::string entities = folder + "/a&lt;b&gt;&amp;&quot;c.json";
  EXPECT_THAT(html,
              HasSubstr("<title>Bellman report: " + entities + "</title>"));
  EXPECT_EQ(html.find("<title>"), html.rfind("<title>"));
  EXPECT_THAT(html, HasSubstr("<h1>Bellman report: " + entities + "</h1>"));
  EXPECT_THAT(html, HasSubstr("<td>x|y</td>"));
  EXPECT_THAT(html, HasSubstr("<td>&lt;i&gt;n&lt;/i&gt;</td>"));
  EXPECT_THAT(html, HasSubstr("<td>*g*</td>"));
  EXPECT_EQ(html.find("<i>"), std::string::npos);
  EXPECT_EQ(html.find("<em>g</em>"), std::string::npos);
  EXPECT_EQ(html.find("raw HTML omitted"), std::string::npos);
}

TEST_F(ReportTest, RefusesOutputsItCannotOwn) {
  const fs::path file = Write("a_file", "keep me\n");
  ExpectFailure("report --out " + file.string(), 1, "is not a folder");
  EXPECT_EQ(ReadFile(file), "keep me\n");
  const fs::path other = dir_ / "other";
  fs::create_directories(other);
  Write("other/notes.txt", "mine\n");
  ExpectFailure("report --out " + other.string(), 1,
                "holds something other than a Bellman report");
  EXPECT_EQ(ReadFile(other / "notes.txt"), "mine\n");
  ExpectFailure("report --out " + (dir_ / "no" / "such" / "r").string(), 1,
                "no such folder");
  ExpectFailure("report --gamma 1 --out " + (dir_ / "r").string(), 1,
                "--gamma must be in [0, 1)");
  EXPECT_FALSE(fs::exists(dir_ / "r"));
  EXPECT_TRUE(NoPartialFolderIn(dir_));
}

// --out a link to a report: the link stays, the folder it leads to is
// replaced, and the new report was made beside that folder, not beside the
// link.
TEST_F(ReportTest, ReplacesTheFolderALinkLeadsTo) {
  const fs::path real = dir_ / "reports" / "real";
  fs::create_directories(real);
  Write("reports/real/results.json", "{}");
  Write("reports/real/old.txt", "old");
  const fs::path link = dir_ / "report";
  fs::create_directory_symlink("reports/real", link);
  const CommandResult result = RunQuickReport(link);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  ASSERT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(fs::read_symlink(link), "reports/real");
  EXPECT_TRUE(
      nlohmann::json::parse(ReadFile(real / "results.json")).contains("model"));
  EXPECT_FALSE(fs::exists(real / "old.txt"));
  EXPECT_TRUE(NoPartialFolderIn(dir_));
  EXPECT_TRUE(NoPartialFolderIn(dir_ / "reports"));
}

// A map kept in the report folder would go with the folder: refused, and
// the map is still there.
TEST_F(ReportTest, RefusesToReplaceItsOwnInput) {
  fs::create_directories(dir_ / "report");
  Write("report/results.json", "{}");
  const fs::path map = Write("report/lake.txt", "SF\nFG\n");
  ExpectFailure(
      "report --map " + map.string() + " --out " + (dir_ / "report").string(),
      1,
      "error: --map " + map.string() + " is inside --out " +
          (dir_ / "report").string() +
          ", which the report replaces; move it or choose another "
          "--out\n");
  EXPECT_EQ(ReadFile(map), "SF\nFG\n");
}

}  // namespace
}  // namespace bellman
