// End-to-end tests of the `bellman` command: what a user types, what comes
// back.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/tests/cli_fixture.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

TEST_F(CliTest, DefaultSolveDrawsTheCourseGrids) {
  const CommandResult result = Run("solve");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("frozenlake8x8: 64 states, 4 actions"));
  EXPECT_THAT(result.out, HasSubstr("Values\n"));
  EXPECT_THAT(result.out, HasSubstr("Policy (S start, H hole, G goal)\n"));
  EXPECT_THAT(result.out, HasSubstr("value-iteration: converged in"));
  EXPECT_EQ(result.err, "");
}

// Grids up to 40 columns are drawn as text; a wider one gets a note instead,
// the same in every command that draws grids.
TEST_F(CliTest, GridsWiderThanFortyColumnsAreNotDrawn) {
  const CommandResult drawn = Run("solve --random-size 40 --map-seed 3");
  ASSERT_EQ(drawn.exit_code, 0) << drawn.err;
  EXPECT_THAT(drawn.out, HasSubstr("Values\n"));
  EXPECT_THAT(drawn.out, Not(HasSubstr("too large to draw")));
  for (const std::string& command :
       {"solve --random-size 41 --map-seed 3",
        "evaluate --random-size 41 --map-seed 3 --method exact"}) {
    const CommandResult wide = Run(command);
    ASSERT_EQ(wide.exit_code, 0) << command << ": " << wide.err;
    EXPECT_THAT(wide.out,
                HasSubstr("(a 41x41 grid is too large to draw as text; "
                          "--format json gives every value)\n\n"))
        << command;
    EXPECT_THAT(wide.out, Not(HasSubstr("Values\n"))) << command;
  }
}

// The JSON answer is the library's answer: same values, policy and iteration
// count as Plan() on the same model with the same options.
TEST_F(CliTest, JsonMatchesTheLibrary) {
  for (const char* algorithm : {"value-iteration", "policy-iteration"}) {
    SCOPED_TRACE(algorithm);
    const CommandResult result = Run(
        std::string("solve --world frozenlake4x4 --format json --algorithm ") +
        algorithm);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const nlohmann::json json = nlohmann::json::parse(result.out);
    PlanningOptions options;
    options.algorithm = ParsePlanningAlgorithm(algorithm);
    const PlanningResult expected =
        Plan(BuildFrozenLake(FrozenLake4x4Map()), options);
    EXPECT_EQ(json["world"], "frozenlake4x4");
    EXPECT_EQ(json["num_states"], 16);
    EXPECT_EQ(json["num_actions"], 4);
    EXPECT_EQ(json["algorithm"], algorithm);
    EXPECT_EQ(json["converged"], true);
    EXPECT_EQ(json["iterations"], expected.summary.iterations);
    EXPECT_EQ(json["policy"].get<std::vector<int>>(), expected.policy);
    const std::vector<double> values =
        json["values"].get<std::vector<double>>();
    ASSERT_EQ(values.size(), expected.values.size());
    // JSON numbers round-trip doubles exactly (nlohmann prints 17 digits).
    for (size_t s = 0; s < values.size(); ++s)
      EXPECT_EQ(values[s], expected.values[s]);
    for (const char* field : {"gamma", "residual", "bound", "policy_loss_bound",
                              "grid", "action_names"}) {
      EXPECT_TRUE(json.contains(field)) << field;
    }
    // Wall-clock fields only with --timings, so that this JSON is the same on
    // every run.
    EXPECT_FALSE(json.contains("seconds"));
    EXPECT_FALSE(json.contains("build_seconds"));
  }
}

// --timings adds every wall-clock field, each a duration (>= 0), to solve
// (with the LP's own time under --algorithm lp) and to irl.
TEST_F(CliTest, TimingsAddTheWallClockFields) {
  const std::pair<std::string, std::vector<std::string>> runs[] = {
      {"solve --world frozenlake4x4", {"seconds", "build_seconds"}},
      {"solve --world frozenlake4x4 --algorithm lp",
       {"seconds", "build_seconds", "lp_seconds"}},
      {"irl --world frozenlake4x4", {"seconds", "build_seconds", "lp_seconds"}},
  };
  for (const auto& [command, fields] : runs) {
    SCOPED_TRACE(command);
    const CommandResult result = Run(command + " --format json --timings");
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const nlohmann::json json = nlohmann::json::parse(result.out);
    for (const std::string& field : fields) {
      ASSERT_TRUE(json.contains(field)) << field;
      EXPECT_GE(json[field].get<double>(), 0.0) << field;
    }
  }
}

TEST_F(CliTest, OutputFileHoldsTheWholeResult) {
  const fs::path output = dir_ / "result.json";
  const CommandResult result =
      Run("solve --format json --output " + output.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.out, "");
  const nlohmann::json json = nlohmann::json::parse(ReadFile(output));
  EXPECT_EQ(json["values"].size(), 64u);
  // Nothing but the output is left in the folder (no temporary file).
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir_))
    ++files;
  EXPECT_EQ(files, 3);  // stdout, stderr, result.json
}

TEST_F(CliTest, IterationLimitIsLoud) {
  const fs::path output = dir_ / "result.json";
  const CommandResult result =
      Run("solve --max-iterations 3 --format json --output " + output.string());
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_THAT(result.err, HasSubstr("NOT CONVERGED"));
  const nlohmann::json json = nlohmann::json::parse(ReadFile(output));
  EXPECT_EQ(json["converged"], false);
  EXPECT_EQ(json["iterations"], 3);
}

TEST_F(CliTest, MapFileIsSolved) {
  const fs::path map = Write("lake.txt", "# a corridor\nSFG\n");
  const CommandResult result = Run("solve --format json --map " + map.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = nlohmann::json::parse(result.out);
  EXPECT_EQ(json["num_states"], 3);
  EXPECT_EQ(json["grid"]["cells"][0], "SFG");
}

// chain2.json: "go" reaches the terminal state with 0.9 (paying 1) and stays
// with 0.1, so V(start) = 0.9 + 0.1 gamma V(start) = 0.9 / (1 - 0.1 gamma).
TEST_F(CliTest, MdpFileIsSolvedExactly) {
  const CommandResult result =
      Run("solve --algorithm policy-iteration --format json --mdp " +
          JsonDataFile("chain2.json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = nlohmann::json::parse(result.out);
  EXPECT_NEAR(json["values"][0].get<double>(), 0.9 / (1.0 - 0.1 * 0.9), 1e-12);
  EXPECT_EQ(json["policy"][0], 1);
  EXPECT_EQ(json["action_names"][1], "go");
  EXPECT_FALSE(json.contains("grid"));
  const CommandResult text = Run("solve --mdp " + JsonDataFile("chain2.json"));
  EXPECT_THAT(text.out, HasSubstr("start"));
  EXPECT_THAT(text.out, HasSubstr("(terminal)"));
}

// The Gymnasium table of the 4x4 lake under the course's rules is the built-in
// world.
TEST_F(CliTest, GymTableSolvesLikeTheBuiltInLake) {
  const nlohmann::json gym = nlohmann::json::parse(
      Run("solve --format json --gym " + JsonDataFile("frozenlake4x4_gym.json"))
          .out);
  const nlohmann::json world = nlohmann::json::parse(
      Run("solve --format json --world frozenlake4x4").out);
  EXPECT_EQ(gym["policy"], world["policy"]);
  EXPECT_EQ(gym["iterations"], world["iterations"]);
  const auto gym_values = gym["values"].get<std::vector<double>>();
  const auto world_values = world["values"].get<std::vector<double>>();
  ASSERT_EQ(gym_values.size(), world_values.size());
  // The same sums in the same order up to merged duplicates: a few ulps at
  // most.
  for (size_t s = 0; s < gym_values.size(); ++s) {
    EXPECT_NEAR(gym_values[s], world_values[s], 1e-14);
  }
}

TEST_F(CliTest, BadMdpFiles) {
  ExpectFailure("solve --mdp " + JsonDataFile("typo_termnal.json"), 1,
                "termnal");
  ExpectFailure(
      "solve --mdp " + Write("broken.json", "{\"states\": 2,").string(), 1,
      "broken.json:1:");
  ExpectFailure(
      "solve --mdp " +
          Write(
              "sum.json",
              R"({"states": 2, "actions": 1, "transitions": [[0, 0, 1, 0.5, 0]],)"
              R"( "terminal": [1]})")
              .string(),
      1, "state 0, action 0: probabilities sum to 0.5, not 1");
  ExpectFailure("solve --mdp " + (dir_ / "absent.json").string(), 1,
                "absent.json: cannot open MDP file: No such file or directory");
  ExpectFailure(
      "solve --mdp " + JsonDataFile("chain2.json") + " --holes-terminal", 1,
      "--holes-terminal applies to lakes, not to --mdp or --gym files");
}

// Every compiled-in backend's LP answer is the optimum policy iteration finds,
// within the bound the run itself reports (the backends stop at their 1e-7
// tolerances).
TEST_F(CliTest, LpPlanningOnEveryBackendMatchesPolicyIteration) {
  const nlohmann::json backends =
      nlohmann::json::parse(Run("backends --format json").out);
  ASSERT_FALSE(backends["backends"].empty());
  const nlohmann::json exact = nlohmann::json::parse(
      Run("solve --algorithm policy-iteration --format json").out);
  for (const auto& backend : backends["backends"]) {
    SCOPED_TRACE(backend.get<std::string>());
    const CommandResult result =
        Run("solve --algorithm lp --format json --lp-backend " +
            backend.get<std::string>());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const nlohmann::json lp = nlohmann::json::parse(result.out);
    EXPECT_EQ(lp["algorithm"], "lp");
    EXPECT_EQ(lp["lp_backend"], backend);
    EXPECT_EQ(lp["lp_status"], "optimal");
    const double bound = lp["bound"].get<double>();
    EXPECT_LT(bound, 1e-5);
    for (size_t s = 0; s < exact["values"].size(); ++s) {
      EXPECT_NEAR(lp["values"][s].get<double>(),
                  exact["values"][s].get<double>(), bound + 1e-12);
    }
  }
}

TEST_F(CliTest, IrlMakesTheCourseExpertOptimal) {
  const CommandResult result = Run("irl --format json");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = nlohmann::json::parse(result.out);
  EXPECT_EQ(json["expert_optimal"], true);
  EXPECT_EQ(json["lp_status"], "optimal");
  EXPECT_GE(json["min_advantage"].get<double>(), -1e-8);
  ASSERT_EQ(json["reward"].size(), 64u);
  for (const auto& r : json["reward"])
    EXPECT_LE(std::abs(r.get<double>()), 1.0 + 1e-9);
  EXPECT_EQ(json["agreement"]["course_rerun"]["within_ties"], 1.0);
  // The solve's summary beside the LP's own fields, and saying the same.
  EXPECT_EQ(json["algorithm"], "irl-" + json["formulation"].get<std::string>());
  EXPECT_EQ(json["termination"], "converged");
  EXPECT_EQ(json["iterations"], json["lp_iterations"]);
  const std::string text = Run("irl").out;
  EXPECT_THAT(text,
              HasSubstr("l1 0.5: LP " + json["lp_backend"].get<std::string>() +
                        ": optimal"));
  EXPECT_THAT(text, HasSubstr("Recovered reward R(s)"));
  EXPECT_THAT(text, HasSubstr("Under R the expert is optimal"));
}

// Along the l1 path the optimum cannot grow (a larger penalty on the same
// feasible set), and past the collapse point R = 0 is the answer, with
// objective 0.
TEST_F(CliTest, IrlPathIsMonotoneAndCollapses) {
  const CommandResult result = Run("irl --l1 0,0.5,1.5 --format json");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = nlohmann::json::parse(result.out);
  const double collapse = json["collapse_l1"].get<double>();
  ASSERT_EQ(json["path"].size(), 3u);
  double previous = std::numeric_limits<double>::infinity();
  for (const auto& point : json["path"]) {
    const double objective = point["objective"].get<double>();
    // The backends' 1e-7 tolerances, scaled by the objective's size (up to
    // ~20).
    EXPECT_LE(objective, previous + 1e-6);
    previous = objective;
    if (point["l1"].get<double>() > collapse) {
      EXPECT_NEAR(objective, 0.0, 1e-6);
      EXPECT_EQ(point["nonzeros"], 0);
    }
  }
}

TEST_F(CliTest, BadIrlInput) {
  ExpectFailure("irl --l1 -1", 1, "--l1 must be >= 0, got -1");
  ExpectFailure("irl --rmax 0", 1, "rmax must be a positive number, got 0");
  ExpectFailure("irl --policy " + Write("short.txt", "0 1 2\n").string(), 1,
                "short.txt: 3 actions for a world of 64 states");
  ExpectFailure("irl --policy " + (dir_ / "none.txt").string(), 1,
                "none.txt: cannot open");
  ExpectFailure("irl --lp-backend foo", 1,
                "unknown LP backend 'foo'; available: ");
  ExpectFailure("solve --algorithm lp --lp-backend foo", 1,
                "unknown LP backend 'foo'");
}

TEST_F(CliTest, MapCommandWritesWhatMapReads) {
  const fs::path map = dir_ / "random.txt";
  ASSERT_EQ(Run("map --random-size 12 --map-seed 5 --output " + map.string())
                .exit_code,
            0);
  const LakeMap parsed = LakeMap::FromFile(map.string());
  EXPECT_EQ(parsed.ToText(), RandomLakeMap(12, 12, 0.2, 5).ToText());
}

TEST_F(CliTest, HelpListsDefaultsAndChoices) {
  const CommandResult result = Run("solve --help");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_THAT(result.out, HasSubstr("--gamma arg (=0.9)"));
  EXPECT_THAT(result.out, HasSubstr("--tolerance arg (=0.001)"));
  EXPECT_THAT(result.out, HasSubstr("modified-policy-iteration"));
  EXPECT_THAT(result.out, HasSubstr("frozenlake4x4"));
  EXPECT_THAT(Run("--help").out, HasSubstr("solve"));
}

TEST_F(CliTest, BadCommandLines) {
  ExpectFailure("solve --gamma 1.5", 1, "gamma must be in [0, 1], got 1.5");
  ExpectFailure("solve --gamma 1", 1,
                "gamma = 1 needs every policy that never reaches a terminal "
                "state to lose without bound");
  ExpectFailure("solve --tolerance -1", 1,
                "tolerance must be a positive number, got -1");
  ExpectFailure("solve --max-iterations 0", 1,
                "--max-iterations must be an integer from 1 to 2^31 - 1");
  ExpectFailure(
      "solve --world mars", 1,
      "unknown world 'mars'; available: frozenlake8x8, frozenlake4x4");
  ExpectFailure("solve --algorithm magic", 1,
                "unknown algorithm 'magic'; available: value-iteration");
  ExpectFailure("solve --format xml", 1, "--format must be text or json");
  ExpectFailure("solve --no-such-option", 2,
                "unrecognised option '--no-such-option'");
  ExpectFailure("solve --gamma abc", 2, "--gamma");
  ExpectFailure("solve --world frozenlake4x4 --random-size 8", 1,
                "choose one model source, not --world and --random-size");
  ExpectFailure("solve --map-seed 3", 1,
                "--map-seed applies only with --random-size");
  ExpectFailure("solve --random-size 1", 1,
                "--random-size must be an integer from 2");
  ExpectFailure("solve --random-size 50 --hole-probability 0.99", 1,
                "lower the hole probability");
  ExpectFailure("solve --success-probability 2", 1,
                "success probability must be in [0, 1]");
  ExpectFailure("frobnicate", 2,
                "unknown command 'frobnicate'; available: solve");
}

TEST_F(CliTest, BadMapFiles) {
  ExpectFailure("solve --map " + (dir_ / "missing.txt").string(), 1,
                "missing.txt: cannot open map file: No such file or directory");
  ExpectFailure("solve --map " + Write("two.txt", "SF\nSG\n").string(), 1,
                "two.txt:2:1: a second start cell 'S' (the first is at 1:1)");
  ExpectFailure("solve --map " + Write("none.txt", "FF\nFG\n").string(), 1,
                "exactly one start cell 'S', found none");
  ExpectFailure("solve --map " + Write("nogoal.txt", "SF\nFF\n").string(), 1,
                "at least one goal cell 'G'");
  ExpectFailure("solve --map " + Write("bad.txt", "SFF\nFXG\n").string(), 1,
                "bad.txt:2:2: unknown cell 'X'");
  ExpectFailure("solve --map " + Write("ragged.txt", "SFF\nFG\n").string(), 1,
                "ragged.txt:2:3: row ends after 2 cells but the first row "
                "(line 1) has 3");
  ExpectFailure("solve --map " + Write("empty.txt", "").string(), 1,
                "empty.txt: the map has no rows");
  ExpectFailure(
      "solve --map " + Write("binary.txt", std::string("S\0G", 3)).string(), 1,
      "binary.txt:1:2: unknown cell byte 0x00");
}

TEST_F(CliTest, FailureLeavesThePreviousOutputIntact) {
  const fs::path output = Write("result.json", "previous\n");
  ExpectFailure("solve --gamma 2 --output " + output.string(), 1, "gamma");
  ExpectFailure("solve --map " + (dir_ / "missing.txt").string() +
                    " --output " + output.string(),
                1, "cannot open map file");
  EXPECT_EQ(ReadFile(output), "previous\n");
}

TEST_F(CliTest, UnwritableOutputIsAnError) {
  const fs::path output = dir_ / "no" / "such" / "folder" / "result.json";
  ExpectFailure(
      "solve --output " + output.string(), 1,
      "cannot write " + output.string() + ": No such file or directory");
  EXPECT_FALSE(fs::exists(output));
  ExpectFailure("solve --output " + dir_.string(), 1, "Is a directory");
}

}  // namespace
}  // namespace bellman
