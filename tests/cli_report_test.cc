// `bellman report`: the folder it leaves, and what it refuses.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <regex>
#include <string>

#include "mdp/strings.h"
#include "tests/cli_fixture.h"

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

TEST_F(ReportTest, HoldsEveryNumberOfItsResults) {
  const fs::path out = dir_ / "report";
  const CommandResult result = RunQuickReport(out);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string markdown = ReadFile(out / "report.md");
  const nlohmann::json results =
      nlohmann::json::parse(ReadFile(out / "results.json"));
  std::vector<double> numbers;
  CollectNumbers(results, &numbers);
  ASSERT_GT(numbers.size(), 100u);
  for (const double number : numbers) {
    const std::string printed =
        number == std::round(number) && std::abs(number) < 1e15
            ? StrFormat("%.0f", number)
            : StrFormat("%.4g", number);
    EXPECT_NE(markdown.find(printed), std::string::npos)
        << number << " of results.json is not in report.md";
  }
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
// signal stays ignored (tools/atomic_file.h); the handler is the same. A
// staging folder that a report killed outright left, over a minute old and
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
