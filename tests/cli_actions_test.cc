// Action sets through the command line: a JSON model whose states lack some
// actions, solved, learned, converted and evaluated.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "bellman/tests/cli_fixture.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// mdp_json.h's example with "rest" taken from "near". Every reward is a cost
// but the walk to the goal from "near", so a planner that let "rest" count
// as 0 there (an empty row) would be wrong. By hand at gamma 0.9: from near,
// walk pays 1; from far, walk is worth 0.5 (-1) + 0.5 (-1 + 0.9 * 1) = -0.55
// against rest's -0.2 + 0.9 V(far), whose fixed point is -2: walk wins.
constexpr const char* kMaskedWalk = R"({
  "states": 3, "actions": 2,
  "transitions": [[0, 0, 1, 0.5, -1.0], [0, 0, 2, 0.5, -1.0],
                  [1, 0, 2, 1.0, 1.0], [0, 1, 0, 1.0, -0.2]],
  "terminal": [2],
  "state_names": ["far", "near", "goal"],
  "action_names": ["walk", "rest"],
  "available_actions": [["walk", "rest"], ["walk"], []]
})";

class CliActionsTest : public CliTest {
 protected:
  std::string Path(const std::string& name) { return (dir_ / name).string(); }
};

TEST_F(CliActionsTest, EveryPlannerSolvesAndQValuesAreNullWhereUnavailable) {
  Write("walk.json", kMaskedWalk);
  for (const char* algorithm : {"value-iteration", "policy-iteration", "lp",
                                "finite-horizon --horizon 50"}) {
    SCOPED_TRACE(algorithm);
    const bool finite_horizon = std::string(algorithm).find("finite") == 0;
    const CommandResult result =
        Run(std::string("solve --format json --gamma 0.9 --algorithm ") +
            algorithm + (finite_horizon ? "" : " --q-values") + " --mdp " +
            Path("walk.json"));
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const nlohmann::json solved = nlohmann::json::parse(result.out);
    EXPECT_NEAR(solved["values"][0].get<double>(), -0.55, 1e-6);
    EXPECT_NEAR(solved["values"][1].get<double>(), 1.0, 1e-9);
    EXPECT_EQ(solved["policy"][1], 0);
    if (finite_horizon) continue;
    EXPECT_TRUE(solved["q_values"][1][1].is_null());
    EXPECT_NEAR(solved["q_values"][1][0].get<double>(), 1.0, 1e-9);
    // One action left in "near": no second best, gap 0.
    EXPECT_EQ(solved["action_gaps"][1], 0.0);
  }
}

TEST_F(CliActionsTest, ConvertKeepsTheListsInJsonAndRefusesTheTextFormats) {
  Write("walk.json", kMaskedWalk);
  const CommandResult json =
      Run("convert --to json --mdp " + Path("walk.json"));
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_EQ(nlohmann::json::parse(json.out)["available_actions"],
            nlohmann::json::parse("[[0, 1], [0], [0, 1]]"));
  Write("back.json", json.out);
  const CommandResult again =
      Run("convert --to json --mdp " + Path("back.json"));
  EXPECT_EQ(again.out, json.out);
  for (const char* format : {"cassandra --gamma 0.9", "csv"}) {
    const CommandResult refused =
        Run(std::string("convert --to ") + format + " --mdp " +
            Path("walk.json") + " --output " + Path("out.txt"));
    EXPECT_EQ(refused.exit_code, 1);
    EXPECT_THAT(refused.err,
                HasSubstr("format cannot say that an action is not available "
                          "in a state (action 1, rest, in state 1, near); "
                          "write JSON instead"));
    EXPECT_FALSE(std::filesystem::exists(Path("out.txt")));
  }
}

TEST_F(CliActionsTest, LearnAndSimulateStayWithinTheAvailableActions) {
  Write("walk.json", kMaskedWalk);
  const CommandResult learned =
      Run("learn --format json --gamma 0.9 --steps 20000 --mdp " +
          Path("walk.json"));
  ASSERT_EQ(learned.exit_code, 0) << learned.err;
  const nlohmann::json result = nlohmann::json::parse(learned.out);
  EXPECT_TRUE(result["q_values"][1][1].is_null());
  EXPECT_TRUE(result["optimal_q_values"][1][1].is_null());
  EXPECT_EQ(result["policy"][1], 0);
  const CommandResult uniform =
      Run("evaluate --format json --gamma 0.9 --method exact --policy-kind "
          "uniform --mdp " +
          Path("walk.json"));
  ASSERT_EQ(uniform.exit_code, 0) << uniform.err;
  // The uniform policy walks from near for sure: V(near) = 1.
  EXPECT_NEAR(
      nlohmann::json::parse(uniform.out)["exact_values"][1].get<double>(), 1.0,
      1e-9);
}

}  // namespace
}  // namespace bellman
