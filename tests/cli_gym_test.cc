// `--gym` against Gymnasium's own backup, V(s) = max_a sum_k p_k (r_k +
// gamma (1 - terminated_k) V(s2_k)), computed here by a value iteration over
// the JSON text's [p, s2, r, terminated] lists, sharing no code with the
// importer. The tables: small ones written so that the rule changes the
// optimal policy, FrozenLake, and Taxi and CliffWalking generated from the
// dynamics Gymnasium documents (gymnasium/envs/toy_text/taxi.py and
// cliffwalking.py). Every command's output has one entry per table state,
// also where the model holds a sink for terminated transitions.
#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "bellman/tests/cli_fixture.h"

namespace bellman {
namespace {

using Json = nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

// One outcome as Gymnasium lists it.
Json Outcome(double p, int next_state, double reward, bool terminated) {
  return Json::array({p, next_state, reward, terminated});
}

// Q(s, a) under Gymnasium's backup of `values`.
double GymnasiumQ(const Json& table, int s, int a,
                  const std::vector<double>& values, double gamma) {
  double q = 0.0;
  for (const Json& outcome : table[std::to_string(s)][std::to_string(a)]) {
    const double p = outcome[0].get<double>();
    const int next_state = outcome[1].get<int>();
    const double reward = outcome[2].get<double>();
    const bool terminated = outcome[3].get<bool>();
    q += p * (reward + (terminated ? 0.0 : gamma * values[next_state]));
  }
  return q;
}

// V* by value iteration until the sup-norm change is below 1e-13, so within
// 1e-13 gamma / (1 - gamma) of the fixed point (1e-11 at gamma 0.99).
std::vector<double> GymnasiumValues(const Json& table, double gamma) {
  const int S = static_cast<int>(table.size());
  const int A = static_cast<int>(table["0"].size());
  std::vector<double> values(S, 0.0);
  for (int sweep = 0; sweep < 100000; ++sweep) {
    std::vector<double> next(S, -INFINITY);
    double change = 0.0;
    for (int s = 0; s < S; ++s) {
      for (int a = 0; a < A; ++a) {
        next[s] = std::max(next[s], GymnasiumQ(table, s, a, values, gamma));
      }
      change = std::max(change, std::abs(next[s] - values[s]));
    }
    values = std::move(next);
    if (change < 1e-13) break;
  }
  return values;
}

// Taxi-v3: 500 states ((row * 5 + col) * 5 + passenger) * 4 + destination,
// actions south, north, east, west, pickup, drop-off; -1 a step, -10 for an
// illegal pickup or drop-off, +20 and terminated for the delivery, after
// which the passenger stands at the destination (a state also reached by
// moving there with the passenger already delivered).
Json TaxiTable() {
  const std::array<const char*, 7> map = {
      "+---------+", "|R: | : :G|", "| : | : : |", "| : : : : |",
      "| | : | : |", "|Y| : |B: |", "+---------+"};
  const std::array<std::pair<int, int>, 4> locations = {
      {{0, 0}, {0, 4}, {4, 0}, {4, 3}}};
  const auto encode = [](int row, int col, int passenger, int destination) {
    return ((row * 5 + col) * 5 + passenger) * 4 + destination;
  };
  Json table = Json::object();
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 5; ++col) {
      for (int passenger = 0; passenger < 5; ++passenger) {
        for (int destination = 0; destination < 4; ++destination) {
          Json actions = Json::object();
          const std::pair<int, int> taxi = {row, col};
          for (int action = 0; action < 6; ++action) {
            int new_row = row, new_col = col, new_passenger = passenger;
            double reward = -1.0;
            bool terminated = false;
            if (action == 0) new_row = std::min(row + 1, 4);
            if (action == 1) new_row = std::max(row - 1, 0);
            if (action == 2 && map[1 + row][2 * col + 2] == ':') {
              new_col = std::min(col + 1, 4);
            } else if (action == 3 && map[1 + row][2 * col] == ':') {
              new_col = std::max(col - 1, 0);
            } else if (action == 4) {
              if (passenger < 4 && taxi == locations[passenger]) {
                new_passenger = 4;
              } else {
                reward = -10.0;
              }
            } else if (action == 5) {
              const auto at =
                  std::find(locations.begin(), locations.end(), taxi);
              if (taxi == locations[destination] && passenger == 4) {
                new_passenger = destination;
                terminated = true;
                reward = 20.0;
              } else if (at != locations.end() && passenger == 4) {
                new_passenger = static_cast<int>(at - locations.begin());
              } else {
                reward = -10.0;
              }
            }
            actions[std::to_string(action)] = Json::array({Outcome(
                1.0, encode(new_row, new_col, new_passenger, destination),
                reward, terminated)});
          }
          table[std::to_string(encode(row, col, passenger, destination))] =
              std::move(actions);
        }
      }
    }
  }
  return table;
}

// CliffWalking-v0: a 4 x 12 grid, state row * 12 + col; actions up, right,
// down, left; -1 a step, -100 and back to the start (36) for a step into the
// cliff (row 3, columns 1 .. 10); terminated on entering the goal 47, whose
// own rows lead away again.
Json CliffWalkingTable() {
  constexpr int kRows = 4, kCols = 12, kStart = 36;
  const std::array<std::pair<int, int>, 4> moves = {
      {{-1, 0}, {0, 1}, {1, 0}, {0, -1}}};
  Json table = Json::object();
  for (int s = 0; s < kRows * kCols; ++s) {
    Json actions = Json::object();
    for (int a = 0; a < 4; ++a) {
      const int row = std::clamp(s / kCols + moves[a].first, 0, kRows - 1);
      const int col = std::clamp(s % kCols + moves[a].second, 0, kCols - 1);
      const bool cliff = row == kRows - 1 && col >= 1 && col <= kCols - 2;
      const bool goal = row == kRows - 1 && col == kCols - 1;
      actions[std::to_string(a)] =
          Json::array({cliff ? Outcome(1.0, kStart, -100.0, false)
                             : Outcome(1.0, row * kCols + col, -1.0, goal)});
    }
    table[std::to_string(s)] = std::move(actions);
  }
  return table;
}

// From state 0, "finish" (0) ends the episode on reaching state 1 and pays 1;
// "walk" (1) reaches state 1 and pays nothing, but the episode goes on, and
// state 1 pays 1 for ever: Q(0, walk) = gamma / (1 - gamma) = 9 at gamma 0.9,
// Q(0, finish) = 1. Making state 1 terminal, because it is reached with
// terminated = true, would make "finish" optimal.
Json ReachedBothWaysTable() {
  return {{"0",
           {{"0", {Outcome(1.0, 1, 1.0, true)}},
            {"1", {Outcome(1.0, 1, 0.0, false)}}}},
          {"1",
           {{"0", {Outcome(1.0, 1, 1.0, false)}},
            {"1", {Outcome(1.0, 0, 0.0, false)}}}}};
}

// State 1 is reached with terminated = true only with probability 0, which
// must change nothing. State 1 pays 1 a step for ever, V(1) = 1 / (1 -
// gamma), so in state 0 "stay" (1) is optimal, Q = gamma V(1) = 9 at gamma
// 0.9, against 2 for "leave" (0), which ends the episode in state 2 (whose
// rows end it too). Making state 1 terminal would make "leave" optimal.
Json ProbabilityZeroTable() {
  return {{"0",
           {{"0", {Outcome(1.0, 2, 2.0, true)}},
            {"1", {Outcome(1.0, 1, 0.0, false), Outcome(0.0, 1, 5.0, true)}}}},
          {"1",
           {{"0", {Outcome(1.0, 1, 1.0, false)}},
            {"1", {Outcome(0.5, 1, 1.0, false), Outcome(0.5, 0, 1.0, false)}}}},
          {"2",
           {{"0", {Outcome(1.0, 2, 0.0, true)}},
            {"1", {Outcome(1.0, 2, 0.0, true)}}}}};
}

// Gymnasium's FrozenLake-v1 on the 4x4 map, slippery: each of a - 1, a, a + 1
// (mod 4) with 1/3, listed separately even where two bump into the same wall;
// 1 and terminated on entering G, terminated on entering H; H and G list
// (1.0, s, 0, True) for every action.
Json GymnasiumFrozenLakeTable() {
  const std::array<const char*, 4> map = {"SFFF", "FHFH", "FFFH", "HFFG"};
  Json table = Json::object();
  for (int s = 0; s < 16; ++s) {
    const int row = s / 4, col = s % 4;
    Json actions = Json::object();
    for (int a = 0; a < 4; ++a) {
      Json outcomes = Json::array();
      if (map[row][col] == 'H' || map[row][col] == 'G') {
        outcomes.push_back(Outcome(1.0, s, 0.0, true));
      } else {
        for (const int b : {(a + 3) % 4, a, (a + 1) % 4}) {
          int r2 = row, c2 = col;
          if (b == 0) c2 = std::max(col - 1, 0);
          if (b == 1) r2 = std::min(row + 1, 3);
          if (b == 2) c2 = std::min(col + 1, 3);
          if (b == 3) r2 = std::max(row - 1, 0);
          const char entered = map[r2][c2];
          outcomes.push_back(Outcome(1.0 / 3.0, r2 * 4 + c2,
                                     entered == 'G' ? 1.0 : 0.0,
                                     entered == 'G' || entered == 'H'));
        }
      }
      actions[std::to_string(a)] = std::move(outcomes);
    }
    table[std::to_string(s)] = std::move(actions);
  }
  return table;
}

class CliGymTest : public CliTest {
 protected:
  // `bellman solve --gym` on `table` at `gamma`, to a sup-norm change of
  // 1e-12 (within 1e-10 of V* at gamma 0.99); checks the values against the
  // oracle within 1e-9 and each action against the oracle's Q-values (it
  // must be among the best within 1e-9), and returns the policy.
  std::vector<int> ExpectSolvedAsGymnasium(const Json& table, double gamma) {
    const std::string file = Write("table.json", table.dump()).string();
    const CommandResult result =
        Run("solve --format json --tolerance 1e-12 --max-iterations 100000 "
            "--gamma " +
            std::to_string(gamma) + " --gym " + file);
    EXPECT_EQ(result.exit_code, 0) << result.err;
    const Json json = Json::parse(result.out);
    const int S = static_cast<int>(table.size());
    const int A = static_cast<int>(table["0"].size());
    EXPECT_EQ(json["num_states"].get<int>(), S);
    const std::vector<double> values =
        json["values"].get<std::vector<double>>();
    const std::vector<int> policy = json["policy"].get<std::vector<int>>();
    const std::vector<double> expected = GymnasiumValues(table, gamma);
    EXPECT_EQ(values.size(), expected.size());
    EXPECT_EQ(policy.size(), expected.size());
    for (int s = 0; s < S && s < static_cast<int>(values.size()); ++s) {
      EXPECT_NEAR(values[s], expected[s], 1e-9) << "state " << s;
      double best = -INFINITY;
      for (int a = 0; a < A; ++a) {
        best = std::max(best, GymnasiumQ(table, s, a, expected, gamma));
      }
      EXPECT_GE(GymnasiumQ(table, s, policy[s], expected, gamma), best - 1e-9)
          << "state " << s;
    }
    return policy;
  }
};

TEST_F(CliGymTest, ATargetReachedBothWaysKeepsItsValueAndChangesThePolicy) {
  const std::vector<int> policy =
      ExpectSolvedAsGymnasium(ReachedBothWaysTable(), 0.9);
  ASSERT_EQ(policy.size(), 2u);
  EXPECT_EQ(policy[0], 1);  // walk: 9 against 1 for finishing
}

TEST_F(CliGymTest, AnOutcomeOfProbabilityZeroChangesNothing) {
  const std::vector<int> policy =
      ExpectSolvedAsGymnasium(ProbabilityZeroTable(), 0.9);
  ASSERT_EQ(policy.size(), 3u);
  EXPECT_EQ(policy[0], 1);
}

TEST_F(CliGymTest, FrozenLakeTablesSolveAsGymnasiumWithNoSink) {
  ExpectSolvedAsGymnasium(GymnasiumFrozenLakeTable(), 0.9);
  ExpectSolvedAsGymnasium(
      Json::parse(ReadFile(JsonDataFile("frozenlake4x4_gym.json"))), 0.9);
  // The goal stays a terminal state of the table itself, as a lake's is.
  const CommandResult text =
      Run("solve --gym " + JsonDataFile("frozenlake4x4_gym.json"));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("16 states"));
  EXPECT_THAT(text.out, HasSubstr("s15"));
  EXPECT_THAT(text.out, HasSubstr("(terminal)"));
}

TEST_F(CliGymTest, CliffWalkingSolvesAsGymnasium) {
  ExpectSolvedAsGymnasium(CliffWalkingTable(), 0.9);
}

TEST_F(CliGymTest, TaxiSolvesAsGymnasium) {
  ExpectSolvedAsGymnasium(TaxiTable(), 0.9);
  ExpectSolvedAsGymnasium(TaxiTable(), 0.99);
}

// Every command on a table whose model holds the sink shows the table's
// states only, and reads per-state files with one entry per table state.
TEST_F(CliGymTest, EveryOutputShowsOneEntryPerTableState) {
  const Json table = ReachedBothWaysTable();
  const std::string gym =
      " --gym " + Write("table.json", table.dump()).string();
  const std::vector<double> optimal = GymnasiumValues(table, 0.9);

  const CommandResult text = Run("solve" + gym);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr(": 2 states, 2 actions"));
  EXPECT_THAT(text.out, HasSubstr("\ns1 "));
  EXPECT_THAT(text.out, Not(HasSubstr("\ns2 ")));

  // The optimal policy as a file of two actions; three are too many.
  const std::string policy = Write("policy.txt", "1 0").string();
  const CommandResult evaluated =
      Run("evaluate --method exact --format json --policy " + policy + gym);
  ASSERT_EQ(evaluated.exit_code, 0) << evaluated.err;
  const Json evaluation = Json::parse(evaluated.out);
  EXPECT_EQ(evaluation["num_states"], 2);
  for (const char* key : {"values", "exact_values", "state_weights"}) {
    EXPECT_EQ(evaluation[key].size(), 2u) << key;
  }
  for (int s = 0; s < 2; ++s) {
    EXPECT_NEAR(evaluation["exact_values"][s].get<double>(), optimal[s], 1e-9);
  }
  ExpectFailure(
      "evaluate --policy " + Write("long.txt", "1 0 0").string() + gym, 1,
      "3 actions for a world of 2 states");

  // A feature file has one row per table state; LSTD on the model's own
  // transitions with one-hot rows is V^pi exactly.
  const std::string features = Write("phi.txt", "1 0\n0 1\n").string();
  const CommandResult lstd =
      Run("evaluate --method lstd --expected --format json --features file:" +
          features + " --policy " + policy + gym);
  ASSERT_EQ(lstd.exit_code, 0) << lstd.err;
  const Json fitted = Json::parse(lstd.out);
  EXPECT_EQ(fitted["num_parameters"], 2);
  for (int s = 0; s < 2; ++s) {
    EXPECT_NEAR(fitted["values"][s].get<double>(), optimal[s], 1e-9);
  }
  const CommandResult tabular =
      Run("evaluate --method lstd --expected --format json" + gym);
  ASSERT_EQ(tabular.exit_code, 0) << tabular.err;
  EXPECT_EQ(Json::parse(tabular.out)["num_parameters"], 2);

  const CommandResult irl = Run("irl --format json --policy " + policy + gym);
  ASSERT_EQ(irl.exit_code, 0) << irl.err;
  const Json inverse = Json::parse(irl.out);
  EXPECT_EQ(inverse["num_states"], 2);
  for (const char* key : {"reward", "expert_policy", "replanned_policy",
                          "replanned_policy_lp_model"}) {
    EXPECT_EQ(inverse[key].size(), 2u) << key;
  }
  // Nothing of the world is left in the sink to reward: ||R||_1 and the
  // count of rewarded states are those of the table's states.
  double l1_norm = 0.0;
  int nonzeros = 0;
  for (const Json& r : inverse["reward"]) {
    l1_norm += std::abs(r.get<double>());
    nonzeros += r.get<double>() != 0.0;
  }
  EXPECT_NEAR(inverse["reward_l1_norm"].get<double>(), l1_norm, 1e-12);
  EXPECT_EQ(inverse["nonzeros"].get<int>(), nonzeros);
  const CommandResult irl_text = Run("irl --policy " + policy + gym);
  ASSERT_EQ(irl_text.exit_code, 0) << irl_text.err;
  EXPECT_THAT(irl_text.out, HasSubstr(": 2 states, 2 actions"));

  const CommandResult pg =
      Run("pg --format json --iterations 5 --episodes 4" + gym);
  ASSERT_EQ(pg.exit_code, 0) << pg.err;
  const Json trained = Json::parse(pg.out);
  EXPECT_EQ(trained["num_states"], 2);
  EXPECT_EQ(trained["theta"].size(), 4u);
  EXPECT_EQ(trained["policy"].size(), 2u);
  EXPECT_EQ(trained["most_likely_actions"].size(), 2u);
  const CommandResult check =
      Run("pg --check --check-episodes 10 --format json" + gym);
  ASSERT_EQ(check.exit_code, 0) << check.err;
  const Json checked = Json::parse(check.out);
  EXPECT_EQ(checked["exact_gradient"].size(), 4u);
  for (const Json& estimator : checked["estimators"]) {
    EXPECT_EQ(estimator["estimate"].size(), 4u);
  }

  const std::filesystem::path out = dir_ / "report";
  const CommandResult report =
      Run("report --quiet --pg-iterations 5 --out " + out.string() + gym);
  ASSERT_EQ(report.exit_code, 0) << report.err;
  const Json results = Json::parse(ReadFile(out / "results.json"));
  EXPECT_EQ(results["model"]["num_states"], 2);
  EXPECT_EQ(results["planning"]["vi_values"].size(), 2u);
  for (const Json& run : results["irl"]["runs"]) {
    EXPECT_EQ(run["reward"].size(), 2u);
  }
  const std::string markdown = ReadFile(out / "report.md");
  EXPECT_THAT(markdown, HasSubstr("2 states, 2 actions"));
  EXPECT_THAT(markdown, Not(HasSubstr("| s2 |")));
}

}  // namespace
}  // namespace bellman
