// The conventions of every command line: empty values, options that do not
// apply to what was chosen, the forms of integers, help and version, and text
// files as Windows editors write them.
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "bellman/tests/cli_fixture.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

const char* const kCommands[] = {"solve",    "irl",   "pg",     "evaluate",
                                 "simulate", "learn", "report", "backends",
                                 "worlds",   "map"};

// The options of `command` that take a value, read from its --help: Boost
// prints "--name arg" (or "-o [ --output ] FILE") for those, and a switch's
// name followed by the column of spaces before its help.
std::vector<std::string> ValueOptions(const std::string& command,
                                      CommandResult help) {
  EXPECT_EQ(help.exit_code, 0) << command;
  std::vector<std::string> options;
  const std::regex with_value(
      R"(^  (?:-\w \[ )?--([a-z0-9-]+)(?: \])? [^\s\]])");
  std::istringstream lines(help.out);
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (std::regex_search(line, match, with_value)) {
      options.push_back(match[1]);
    }
  }
  return options;
}

class OptionsTest : public CliTest {};

// Every option of every command that takes a value refuses an empty one and a
// blank one, naming itself: `--mdp "$FILE"` with FILE unset must not mean "no
// --mdp". Read from --help, so a new option is covered the day it is added.
TEST_F(OptionsTest, EveryValueOptionRefusesAnEmptyValue) {
  std::set<std::string> seen;
  for (const std::string command : kCommands) {
    const std::vector<std::string> options =
        ValueOptions(command, Run(command + " --help"));
    EXPECT_FALSE(options.empty()) << command;
    for (const std::string& option : options) {
      seen.insert(option);
      ExpectFailure(command + " --" + option + " ''", 2,
                    "bellman " + command +
                        ": error: the argument ('') for "
                        "option '--" +
                        option + "' is empty (see `bellman " + command +
                        " --help`)");
    }
  }
  // Options known to take names, so the help reader cannot quietly find none.
  for (const char* option : {"mdp", "map", "gym", "output", "policy", "plot",
                             "out", "world", "features", "l1", "seed"}) {
    EXPECT_TRUE(seen.count(option)) << option;
  }
  // Blank is empty too, for file names above all.
  for (const char* args :
       {"solve --mdp", "solve --map", "solve --gym", "solve --output",
        "irl --policy", "pg --plot", "report --out"}) {
    const std::string option = std::strchr(args, '-');
    ExpectFailure(std::string(args) + "='  '", 2,
                  "the argument ('  ') for option '" + option + "' is blank");
  }
  // The short form names the long one.
  ExpectFailure("map -o ''", 2, "option '--output' is empty");
}

TEST_F(OptionsTest, AFileNameWithSpacesInsideIsStillAName) {
  const std::filesystem::path map = Write(" lake 4.txt", "SF\nFG\n");
  const CommandResult result = Run("map --map '" + map.string() + "'");
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.out, "SF\nFG\n");
}

struct Inapplicable {
  std::string args;     // after "bellman "
  std::string message;  // the whole error, after "bellman CMD: error: "
  std::string applies;  // the same option where it applies: runs
};

// Each option given where it has no effect is an error naming it and its
// scope; beside each, the run where it applies succeeds, so the rule is not
// simply "always refused".
TEST_F(OptionsTest, OptionsThatDoNotApplyAreRefused) {
  const std::string lake = " --world frozenlake4x4";
  const std::vector<Inapplicable> cases = {
      {"solve --evaluation-sweeps 3",
       "--evaluation-sweeps applies only with --algorithm "
       "modified-policy-iteration",
       "solve --algorithm modified-policy-iteration --evaluation-sweeps 3"},
      {"solve --algorithm policy-iteration --tolerance 1e-6",
       "--tolerance applies only with --algorithm value-iteration, "
       "gauss-seidel, modified-policy-iteration, inexact-policy-iteration or "
       "relative-value-iteration",
       "solve --algorithm gauss-seidel --tolerance 1e-6"},
      {"solve --horizon 5",
       "--horizon applies only with --algorithm finite-horizon",
       "solve --algorithm finite-horizon --horizon 5"},
      {"solve --algorithm finite-horizon --horizon 5 --q-values",
       "--q-values applies only with --algorithm value-iteration, "
       "gauss-seidel, policy-iteration, modified-policy-iteration, "
       "inexact-policy-iteration or lp",
       "solve --algorithm policy-iteration --q-values"},
      {"solve --algorithm relative-value-iteration --gamma 0.95",
       "--gamma does not apply to --algorithm relative-value-iteration (the "
       "average reward has no discount)",
       "solve --gamma 0.95"},
      {"solve --algorithm lp --max-iterations 5",
       "--max-iterations does not apply to --algorithm lp "
       "(--lp-iteration-limit limits the LP)",
       "solve --algorithm policy-iteration --max-iterations 50"},
      {"solve --lp-backend glpk",
       "--lp-backend applies only with --algorithm lp",
       "solve --algorithm lp --lp-backend glpk"},
      {"solve --lp-method barrier",
       "--lp-method applies only with --algorithm lp",
       "solve --algorithm lp --lp-method automatic"},
      {"solve --lp-iteration-limit 100",
       "--lp-iteration-limit applies only with --algorithm lp",
       "solve --algorithm lp --lp-iteration-limit 100000"},
      {"solve --lp-time-limit 10",
       "--lp-time-limit applies only with --algorithm lp",
       "solve --algorithm lp --lp-time-limit 100"},
      {"solve --timings", "--timings applies only with --format json",
       "solve --timings --format json"},
      {"solve --ascii --format json", "--ascii applies only with --format text",
       "solve --ascii"},
      {"irl --ascii --format json", "--ascii applies only with --format text",
       "irl --ascii"},
      {"evaluate --method exact --features poly:2",
       "--features applies only with --method td, fitted-td or lstd",
       "evaluate --method lstd --features poly:2 --samples 2000"},
      {"evaluate --method exact --samples 100",
       "--samples applies only where samples are drawn (--method td, or "
       "fitted-td and lstd without --expected)",
       "evaluate --method lstd --samples 2000"},
      {"evaluate --method lstd --expected --nu on-policy",
       "--nu applies only where samples are drawn (--method td, or fitted-td "
       "and lstd without --expected)",
       "evaluate --method lstd --nu on-policy --samples 2000"},
      {"evaluate --method exact --seed 3",
       "--seed applies only where samples are drawn (--method td, or "
       "fitted-td and lstd without --expected) or a network is initialised "
       "(nn features)",
       "evaluate --method fitted-td --expected --features nn:2 --seed 3 "
       "--max-outer-iterations 3"},
      {"evaluate --samples 100 --horizon 5",
       "--horizon applies only where samples come from episodes (--nu "
       "on-policy or replay)",
       "evaluate --samples 100 --nu on-policy --horizon 5"},
      {"evaluate --samples 100 --nu on-policy --buffer-size 50",
       "--buffer-size applies only with --method td and --nu replay",
       "evaluate --samples 100 --nu replay --buffer-size 50"},
      {"evaluate --method exact --expected",
       "--expected applies only with --method fitted-td or lstd",
       "evaluate --method lstd --expected"},
      {"evaluate --method lstd --step-size 0.1",
       "--step-size applies only with --method td",
       "evaluate --samples 100 --step-size 0.1"},
      {"evaluate --samples 100 --step-schedule constant --step-decay 50",
       "--step-decay applies only with --step-schedule decaying",
       "evaluate --samples 100 --step-decay 50"},
      {"evaluate --method td --samples 100 --ridge 0.1",
       "--ridge applies only with --method lstd",
       "evaluate --method lstd --samples 100 --ridge 0.1"},
      {"evaluate --method lstd --samples 100 --loss huber",
       "--loss applies only with --method fitted-td",
       "evaluate --method fitted-td --samples 100 --loss huber "
       "--max-outer-iterations 3"},
      {"evaluate --method fitted-td --samples 100 --loss-scale 2",
       "--loss-scale applies only with --loss huber or soft-l1",
       "evaluate --method fitted-td --samples 100 --loss soft-l1 "
       "--loss-scale 2 --max-outer-iterations 3"},
      {"evaluate --policy-kind optimal --policy tests/data/errors/missing.txt",
       "--policy-kind applies only without --policy",
       "evaluate --policy-kind uniform --samples 100"},
      {"pg --check --iterations 5",
       "--iterations applies only to training, not with --check",
       "pg --iterations 5"},
      {"pg --check --estimator reward-to-go",
       "--estimator applies only to training, not with --check",
       "pg --iterations 5 --estimator reward-to-go"},
      {"pg --check --ascii",
       "--ascii applies only to training, not with --check",
       "pg --iterations 5 --ascii"},
      {"pg --check-episodes 10", "--check-episodes applies only with --check",
       "pg --check --check-episodes 10"},
      {"pg --estimator full-return --baseline td",
       "--baseline applies only with --estimator baseline or --check",
       "pg --iterations 5 --estimator baseline --baseline td"},
      {"pg --ascent plain --probability-floor 0.1",
       "--probability-floor applies only with --ascent natural",
       "pg --iterations 5 --probability-floor 0.1"},
      {"pg --iterations 5 --timings",
       "--timings applies only with --format json",
       "pg --iterations 5 --timings --format json"},
  };
  for (const Inapplicable& c : cases) {
    const std::string command = c.args.substr(0, c.args.find(' '));
    ExpectFailure(c.args + lake, 1,
                  "bellman " + command + ": error: " + c.message + "\n");
    SCOPED_TRACE(c.applies);
    const CommandResult result = Run(c.applies + lake + " -q");
    EXPECT_THAT(result.exit_code, ::testing::AnyOf(0, 3)) << result.err;
  }
}

// An option at its default value is not "given", however it is spelt out by
// the command's defaults: only the user's words count.
TEST_F(OptionsTest, DefaultsOfInapplicableOptionsAreFine) {
  const CommandResult result =
      Run("solve --world frozenlake4x4 --algorithm lp --format json");
  EXPECT_EQ(result.exit_code, 0) << result.err;
}

// The JSON's settings are those the run read: --epsilon replaces the
// tolerance, policy iteration stops on no tolerance, and the LP reads neither
// the tolerance nor the iteration limit; each such one is null.
TEST_F(OptionsTest, SettingsTheRunDidNotReadAreNull) {
  struct Case {
    const char* options;
    nlohmann::json tolerance;
    nlohmann::json max_iterations;
  };
  for (const Case& c :
       {Case{"", 1e-3, 1000}, Case{"--epsilon 1e-6", nullptr, 1000},
        Case{"--algorithm policy-iteration", nullptr, 1000},
        Case{"--algorithm lp", nullptr, nullptr}}) {
    SCOPED_TRACE(c.options);
    const CommandResult result = Run(
        std::string("solve --world frozenlake4x4 --format json ") + c.options);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const nlohmann::json json = nlohmann::json::parse(result.out);
    EXPECT_EQ(json["tolerance"], c.tolerance);
    EXPECT_EQ(json["max_iterations"], c.max_iterations);
  }
}

// 1e6, 1e+06, 1000000.0 and 1000000 are the same integer: the run's JSON is
// byte for byte the same, and says the integer.
TEST_F(OptionsTest, IntegersAcceptTheFormsPeopleType) {
  const std::string solve =
      "solve --world frozenlake4x4 --format json --max-iterations ";
  const CommandResult plain = Run(solve + "30");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(nlohmann::json::parse(plain.out)["max_iterations"], 30);
  for (const char* form : {"3e1", "3E1", "3e+01", "30.0", "3.0e1", "+30",
                           "300e-1", "0.3e2", "030"}) {
    SCOPED_TRACE(form);
    const CommandResult result = Run(solve + form);
    EXPECT_EQ(result.exit_code, 0) << result.err;
    EXPECT_EQ(result.out, plain.out);
  }
  // Seeds span the whole of uint64_t; a double would round these.
  const std::string map = "map --random-size 5 --map-seed ";
  const CommandResult largest = Run(map + "18446744073709551615");
  ASSERT_EQ(largest.exit_code, 0) << largest.err;
  EXPECT_EQ(Run(map + "1.8446744073709551615e19").out, largest.out);
  const CommandResult ten = Run(map + "10000000000000000000");
  ASSERT_EQ(ten.exit_code, 0) << ten.err;
  EXPECT_EQ(Run(map + "1e19").out, ten.out);
  EXPECT_NE(ten.out, largest.out);
  EXPECT_EQ(Run(map + "-0").out, Run(map + "0").out);
}

TEST_F(OptionsTest, WhatIsNoIntegerInRangeIsRefusedNamingTheRange) {
  for (const char* form :
       {"1.5", "1e30", "-3", "0", "abc", "1e-1", "0x10", "1e", "e1", ".",
        "2..0", "1e1.5", "inf", "nan", "2147483648", "1 0"}) {
    ExpectFailure(std::string("solve --max-iterations '") + form + "'", 1,
                  std::string("bellman solve: error: --max-iterations must "
                              "be an integer from 1 to 2^31 - 1, got '") +
                      form + "'\n");
  }
  ExpectFailure("evaluate --samples 1e10", 1,
                "--samples must be an integer from 1 to 2147483648, got "
                "'1e10'");
  ExpectFailure("solve --random-size 8 --map-seed 1.8446744073709551616e19", 1,
                "--map-seed must be an integer from 0 to 2^64 - 1, got "
                "'1.8446744073709551616e19'");
  ExpectFailure("solve --algorithm lp --lp-iteration-limit 2.5", 1,
                "--lp-iteration-limit must be an integer from 0 to 2^31 - 1, "
                "got '2.5'");
  ExpectFailure("pg --episodes 1e0", 1,
                "--episodes must be an integer from 2 to 2^31 - 1, got '1e0'");
}

// The version is the one project() sets in CMakeLists.txt.
TEST_F(OptionsTest, VersionIsTheProjectVersion) {
  std::ifstream cmake(SourceDir() / "CMakeLists.txt");
  const std::string text((std::istreambuf_iterator<char>(cmake)), {});
  std::smatch match;
  ASSERT_TRUE(std::regex_search(
      text, match, std::regex(R"(project\(Bellman VERSION ([0-9.]+))")));
  for (const char* flag : {"--version", "-V"}) {
    const CommandResult result = Run(flag);
    EXPECT_EQ(result.exit_code, 0);
    EXPECT_EQ(result.out, "bellman " + match[1].str() + "\n");
    EXPECT_EQ(result.err, "");
  }
  ExpectFailure("--version solve", 2,
                "bellman: error: --version takes no arguments");
}

TEST_F(OptionsTest, HelpCommandIsTheCommandsHelp) {
  const CommandResult usage = Run("help");
  EXPECT_EQ(usage.exit_code, 0);
  EXPECT_THAT(usage.out, StartsWith("Usage: bellman COMMAND"));
  EXPECT_EQ(Run("--help").out, usage.out);
  EXPECT_EQ(Run("-h").out, usage.out);
  // Help about help is the usage too.
  for (const std::string about_help :
       {"help --help", "--help help", "help -h"}) {
    const CommandResult help = Run(about_help);
    EXPECT_EQ(help.exit_code, 0) << about_help;
    EXPECT_EQ(help.out, usage.out) << about_help;
  }
  for (const std::string command : kCommands) {
    const CommandResult help = Run("help " + command);
    EXPECT_EQ(help.exit_code, 0) << command;
    EXPECT_EQ(help.out, Run(command + " --help").out) << command;
    EXPECT_THAT(help.out, StartsWith("Usage: bellman " + command)) << command;
    EXPECT_THAT(usage.out, HasSubstr("  " + command + " ")) << command;
  }
  ExpectFailure(
      "help nosuch", 2,
      "bellman: error: unknown command 'nosuch'; available: solve, "
      "irl, pg, evaluate, simulate, learn, report, convert, backends, "
      "worlds, map");
  ExpectFailure("help solve irl", 2,
                "bellman: error: help takes one command, as in `bellman help "
                "solve`");
}

constexpr char kByteOrderMark[] = "\xEF\xBB\xBF";

// `text` as a Windows editor saves it: a byte order mark, CRLF line ends.
std::string AsWindowsSavesIt(const std::string& text) {
  std::string saved = kByteOrderMark;
  for (const char c : text) saved += c == '\n' ? "\r\n" : std::string(1, c);
  return saved;
}

class WindowsFilesTest : public CliTest {
 protected:
  // `args` followed by a file holding `text`, and by one holding it as
  // Windows saves it, print the same JSON but for `field`, which names the
  // file.
  void ExpectSameJson(const std::string& args, const std::string& text,
                      const char* field) {
    SCOPED_TRACE(args);
    const CommandResult plain = Run(args + Write("plain", text).string());
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    const CommandResult windows =
        Run(args + Write("windows", AsWindowsSavesIt(text)).string());
    ASSERT_EQ(windows.exit_code, 0) << windows.err;
    nlohmann::json expected = nlohmann::json::parse(plain.out);
    nlohmann::json read = nlohmann::json::parse(windows.out);
    EXPECT_NE(expected[field], read[field]);
    expected.erase(field);
    read.erase(field);
    EXPECT_EQ(read, expected);
  }
};

// What a Windows editor saves reads as the text it shows.
TEST_F(WindowsFilesTest, ReadAsTheirText) {
  ExpectSameJson("solve --format json --map ", "SFFF\nFHFH\nFFFH\nHFFG\n",
                 "world");
  ExpectSameJson("solve --format json --mdp ",
                 ReadFile(JsonDataFile("chain2.json")), "world");
  ExpectSameJson("solve --format json --gym ",
                 ReadFile(JsonDataFile("frozenlake4x4_gym.json")), "world");
  const std::string expert =
      Run("solve --world frozenlake4x4 --format json").out;
  const std::string irl = "irl --world frozenlake4x4 --format json --policy ";
  ExpectSameJson(irl, expert, "expert_source");
  const nlohmann::json solved = nlohmann::json::parse(expert);
  std::string words;
  for (const int a : solved["policy"]) {
    words += std::to_string(a) + "\n";
  }
  ExpectSameJson(irl, words, "expert_source");
}

// The byte order mark takes no column: an error after it points where an
// editor shows the character.
TEST_F(WindowsFilesTest, ByteOrderMarkCountsInNoColumn) {
  const std::filesystem::path map =
      Write("bad.txt", std::string(kByteOrderMark) + "SFX\r\nFFG\r\n");
  ExpectFailure("solve --map " + map.string(), 1,
                map.string() + ":1:3: unknown cell 'X'");
  const std::filesystem::path mdp =
      Write("bad.json", std::string(kByteOrderMark) + "{\"states\": x}");
  ExpectFailure("solve --mdp " + mdp.string(), 1, mdp.string() + ":1:12:");
}

// The builder knows no option; the command that reads the file names the one
// that sets the tolerance.
TEST_F(OptionsTest, RowSumMessageNamesItsOption) {
  ExpectFailure("solve --mdp " +
                    (SourceDir() / "tests/data/errors/row_sum.json").string(),
                1,
                "probabilities sum to 0.9, not 1 (tolerance 1e-09); "
                "--row-sum-tolerance sets the tolerance\n");
  // A tolerance up to 1e-3 passes a row that far from 1 (rescaled); beyond,
  // the tolerance itself is refused.
  const std::filesystem::path near =
      Write("near.json",
            R"({"states": 2, "actions": 1, "terminal": [1], "transitions": )"
            R"([[0, 0, 1, 0.5, 0], [0, 0, 0, 0.4995, 0]]})");
  const CommandResult loose =
      Run("solve --row-sum-tolerance 1e-3 --mdp " + near.string());
  EXPECT_EQ(loose.exit_code, 0) << loose.err;
  ExpectFailure("solve --row-sum-tolerance 0.2 --mdp " + near.string(), 1,
                "row-sum tolerance must be in [0, 0.001], got 0.2\n");
}

}  // namespace
}  // namespace bellman
