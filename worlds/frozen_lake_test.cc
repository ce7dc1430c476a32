#include "bellman/worlds/frozen_lake.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/mdp.h"

namespace bellman {
namespace {

using ::testing::ContainsRegex;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// ---------------------------------------------------------------------------------
// The oracle: the lake's rules as DESIGN.md states them, written without the
// library. Actions 0 left, 1 down, 2 right, 3 up; the intended direction
// happens with p, each perpendicular one (a-1 and a+1 mod 4) with (1-p)/2; a
// move off the map stays put; the reward is that of the cell arrived in.

struct Step2D {
  int drow, dcol;
};
constexpr Step2D kMoves[4] = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}};

double ArrivalReward(char cell, const FrozenLakeDynamics& d) {
  switch (cell) {
    case 'S':
      return d.reward_start;
    case 'F':
      return d.reward_frozen;
    case 'H':
      return d.reward_hole;
    case 'G':
      return d.reward_goal;
  }
  ADD_FAILURE() << "bad cell " << cell;
  return 0.0;
}

bool IsTerminalCell(char cell, const FrozenLakeDynamics& d) {
  return cell == 'G' || (cell == 'H' && d.holes_terminal);
}

struct ProbabilityAndReward {
  double probability = 0.0;
  double reward = 0.0;
};

// next state -> (P(next|s,a), r(s,a,next)).
std::map<int, ProbabilityAndReward> RuleRow(const LakeMap& map,
                                            const FrozenLakeDynamics& d, int s,
                                            int a) {
  const int row = s / map.cols, col = s % map.cols;
  const double slip = (1.0 - d.success_probability) / 2.0;
  const std::pair<int, double> directions[3] = {
      {a, d.success_probability}, {(a + 3) % 4, slip}, {(a + 1) % 4, slip}};
  std::map<int, ProbabilityAndReward> out;
  for (const auto& [direction, p] : directions) {
    if (p == 0.0) continue;
    int r = row + kMoves[direction].drow;
    int c = col + kMoves[direction].dcol;
    if (r < 0 || r >= map.rows || c < 0 || c >= map.cols) {
      r = row;
      c = col;
    }
    const int next = r * map.cols + c;
    out[next].probability += p;
    out[next].reward = ArrivalReward(map.cells[next], d);
  }
  return out;
}

std::map<int, ProbabilityAndReward> StoredRow(const Mdp& mdp, int s, int a) {
  std::map<int, ProbabilityAndReward> out;
  const int64_t r = mdp.row(s, a);
  for (int32_t k = mdp.row_offsets()[r]; k < mdp.row_offsets()[r + 1]; ++k) {
    out[mdp.next_states()[k]] = {mdp.probabilities()[k], mdp.rewards()[k]};
  }
  return out;
}

// Probabilities are sums of at most three of p, (1-p)/2 rescaled by a row sum
// within an ulp of 1, and merged rewards are quotients of such sums: both are
// within a few ulps of the rule's values. 1e-15 absolute (values <= 10) allows
// that.
constexpr double kRuleTolerance = 1e-15;

void ExpectRowFollowsTheRules(const Mdp& mdp, const LakeMap& map,
                              const FrozenLakeDynamics& d, int s, int a) {
  const auto expected = RuleRow(map, d, s, a);
  const auto stored = StoredRow(mdp, s, a);
  ASSERT_EQ(stored.size(), expected.size()) << "state " << s << " action " << a;
  double expected_reward = 0.0;
  for (const auto& [next, pr] : expected) {
    ASSERT_TRUE(stored.count(next))
        << "state " << s << " action " << a << " next " << next;
    EXPECT_NEAR(stored.at(next).probability, pr.probability, kRuleTolerance);
    EXPECT_NEAR(stored.at(next).reward, pr.reward, kRuleTolerance * 10);
    expected_reward += pr.probability * pr.reward;
  }
  EXPECT_NEAR(mdp.expected_reward(s, a), expected_reward, kRuleTolerance * 10);
}

// ---------------------------------------------------------------------------------
// The model, for every map and every variant of the dynamics.

struct NamedMap {
  std::string name;
  LakeMap map;
};

struct NamedDynamics {
  std::string name;
  FrozenLakeDynamics dynamics;
};

std::vector<NamedMap> ModelMaps() {
  return {
      {"Course8x8", FrozenLake8x8Map()},
      {"Classic4x4", FrozenLake4x4Map()},
      {"Rectangular2x3", LakeMap::FromRows({"SFH", "FFG"})},
      {"Random5x9", RandomLakeMap(5, 9, 0.3, 3)},
      {"OneByTwo", LakeMap::FromRows({"SG"})},
      {"StartInsideTwoGoals", LakeMap::FromRows({"GFH", "FSF", "HFG"})},
  };
}

std::vector<NamedDynamics> ModelDynamics() {
  FrozenLakeDynamics gym;
  gym.success_probability = 1.0 / 3.0;
  FrozenLakeDynamics deterministic;
  deterministic.success_probability = 1.0;
  FrozenLakeDynamics never_intended;
  never_intended.success_probability = 0.0;
  FrozenLakeDynamics holes_terminal;
  holes_terminal.holes_terminal = true;
  FrozenLakeDynamics custom;
  custom.success_probability = 0.8;
  custom.reward_start = -0.5;
  custom.reward_frozen = -0.04;
  custom.reward_hole = -2.0;
  custom.reward_goal = 10.0;
  return {{"Course", {}},
          {"Gymnasium", gym},
          {"Deterministic", deterministic},
          {"NeverIntended", never_intended},
          {"HolesTerminal", holes_terminal},
          {"CustomRewards", custom}};
}

class FrozenLakeModelTest
    : public ::testing::TestWithParam<std::tuple<NamedMap, NamedDynamics>> {};

TEST_P(FrozenLakeModelTest, EveryRowFollowsTheRules) {
  const auto& [named_map, named_dynamics] = GetParam();
  const LakeMap& map = named_map.map;
  const FrozenLakeDynamics& d = named_dynamics.dynamics;
  const Mdp mdp = BuildFrozenLake(map, d);
  ASSERT_EQ(mdp.num_states(), map.rows * map.cols);
  ASSERT_EQ(mdp.num_actions(), 4);
  for (int s = 0; s < mdp.num_states(); ++s) {
    EXPECT_EQ(mdp.is_terminal(s), IsTerminalCell(map.cells[s], d))
        << "state " << s;
    for (int a = 0; a < 4; ++a) {
      if (mdp.is_terminal(s)) {
        EXPECT_TRUE(StoredRow(mdp, s, a).empty()) << "terminal " << s;
      } else {
        ExpectRowFollowsTheRules(mdp, map, d, s, a);
      }
    }
  }
}

TEST_P(FrozenLakeModelTest, CarriesStartGridAndActionNames) {
  const auto& [named_map, named_dynamics] = GetParam();
  const LakeMap& map = named_map.map;
  const Mdp mdp = BuildFrozenLake(map, named_dynamics.dynamics);
  int start = -1;
  for (int s = 0; s < map.rows * map.cols; ++s) {
    if (map.cells[s] == 'S') start = s;
  }
  for (int s = 0; s < mdp.num_states(); ++s) {
    EXPECT_EQ(mdp.start_distribution()[s], s == start ? 1.0 : 0.0)
        << "state " << s;
  }
  ASSERT_TRUE(mdp.grid().has_value());
  EXPECT_EQ(mdp.grid()->rows, map.rows);
  EXPECT_EQ(mdp.grid()->cols, map.cols);
  EXPECT_EQ(mdp.grid()->cells, map.cells);
  EXPECT_EQ(mdp.action_name(kLeft), "left");
  EXPECT_EQ(mdp.action_name(kDown), "down");
  EXPECT_EQ(mdp.action_name(kRight), "right");
  EXPECT_EQ(mdp.action_name(kUp), "up");
}

INSTANTIATE_TEST_SUITE_P(
    MapsAndDynamics, FrozenLakeModelTest,
    ::testing::Combine(::testing::ValuesIn(ModelMaps()),
                       ::testing::ValuesIn(ModelDynamics())),
    [](const auto& info) {
      return std::get<0>(info.param).name + "_" + std::get<1>(info.param).name;
    });

// Hand-computed cells of the 4x4 map (SFFF / FHFH / FFFH / HFFG), course
// dynamics.
std::map<int, ProbabilityAndReward> Row4x4(int s, int a,
                                           const FrozenLakeDynamics& d = {}) {
  return StoredRow(BuildFrozenLake(FrozenLake4x4Map(), d), s, a);
}

TEST(FrozenLakeRulesTest, CornerWallBumpsAreMerged) {
  // State 0, left: left and up both hit a wall (0.5 + 0.25 stay), down 0.25.
  const auto row = Row4x4(0, kLeft);
  ASSERT_EQ(row.size(), 2u);
  EXPECT_DOUBLE_EQ(row.at(0).probability, 0.75);
  EXPECT_DOUBLE_EQ(row.at(4).probability, 0.25);
  EXPECT_EQ(row.at(0).reward, 0.0);  // re-entering S pays S's reward, 0
}

TEST(FrozenLakeRulesTest, EnteringAHolePaysMinusOne) {
  // State 6 (row 1, col 2), down: 10 (F) w.p. 0.5, 5 (H) and 7 (H) w.p. 0.25
  // each.
  const auto row = Row4x4(6, kDown);
  EXPECT_DOUBLE_EQ(row.at(10).probability, 0.5);
  EXPECT_EQ(row.at(10).reward, 0.0);
  EXPECT_DOUBLE_EQ(row.at(5).probability, 0.25);
  EXPECT_EQ(row.at(5).reward, -1.0);
  EXPECT_EQ(row.at(7).reward, -1.0);
  EXPECT_DOUBLE_EQ(
      BuildFrozenLake(FrozenLake4x4Map()).expected_reward(6, kDown), -0.5);
}

TEST(FrozenLakeRulesTest, AWallBumpInsideAHolePaysMinusOneAgain) {
  // State 7 is a hole on the right edge; right: bump (stay, -1) 0.5, up to 3
  // (F) 0.25, down to 11 (H, -1) 0.25. r(7, right) = -0.5 - 0.25 = -0.75.
  const auto row = Row4x4(7, kRight);
  EXPECT_DOUBLE_EQ(row.at(7).probability, 0.5);
  EXPECT_EQ(row.at(7).reward, -1.0);
  EXPECT_EQ(row.at(3).reward, 0.0);
  EXPECT_EQ(row.at(11).reward, -1.0);
  EXPECT_DOUBLE_EQ(
      BuildFrozenLake(FrozenLake4x4Map()).expected_reward(7, kRight), -0.75);
}

TEST(FrozenLakeRulesTest, EnteringTheGoalPaysOneAndTheGoalIsTerminal) {
  // State 14, right: 15 (G, +1) 0.5, up to 10 0.25, down bumps (stay) 0.25.
  const auto row = Row4x4(14, kRight);
  EXPECT_DOUBLE_EQ(row.at(15).probability, 0.5);
  EXPECT_EQ(row.at(15).reward, 1.0);
  EXPECT_DOUBLE_EQ(row.at(14).probability, 0.25);
  const Mdp mdp = BuildFrozenLake(FrozenLake4x4Map());
  EXPECT_DOUBLE_EQ(mdp.expected_reward(14, kRight), 0.5);
  EXPECT_TRUE(mdp.is_terminal(15));
  EXPECT_EQ(mdp.num_terminal_states(), 1);  // holes are not terminal by default
  for (int hole : {5, 7, 11, 12}) EXPECT_FALSE(mdp.is_terminal(hole));
  FrozenLakeDynamics holes_terminal;
  holes_terminal.holes_terminal = true;
  const Mdp absorbing = BuildFrozenLake(FrozenLake4x4Map(), holes_terminal);
  for (int hole : {5, 7, 11, 12}) EXPECT_TRUE(absorbing.is_terminal(hole));
}

TEST(FrozenLakeRulesTest, SuccessProbabilityOneThirdIsGymnasiumsSlipperyLake) {
  FrozenLakeDynamics gym;
  gym.success_probability = 1.0 / 3.0;
  const auto row = Row4x4(6, kDown, gym);
  ASSERT_EQ(row.size(), 3u);
  for (int next : {5, 7, 10}) {
    EXPECT_NEAR(row.at(next).probability, 1.0 / 3.0, kRuleTolerance) << next;
  }
}

TEST(FrozenLakeRulesTest, InvalidDynamicsAreRefused) {
  FrozenLakeDynamics bad_probability;
  bad_probability.success_probability = 1.5;
  EXPECT_THAT([&] { BuildFrozenLake(FrozenLake4x4Map(), bad_probability); },
              ::testing::ThrowsMessage<InvalidInput>(
                  HasSubstr("success probability must be in [0, 1], got 1.5")));
  FrozenLakeDynamics bad_reward;
  bad_reward.reward_goal = std::numeric_limits<double>::infinity();
  EXPECT_THAT([&] { BuildFrozenLake(FrozenLake4x4Map(), bad_reward); },
              ::testing::ThrowsMessage<InvalidInput>(
                  HasSubstr("cell rewards must be finite numbers, got inf")));
}

// ---------------------------------------------------------------------------------
// The built-in maps, exactly as DESIGN.md gives them (row 0 at the top).

TEST(FrozenLakeMapsTest, EightByEightIsTheCoursesMap) {
  const LakeMap map = FrozenLake8x8Map();
  EXPECT_EQ(map.rows, 8);
  EXPECT_EQ(map.cols, 8);
  EXPECT_EQ(
      map.ToText(),
      "SFFFFFFF\nFFFFFFFF\nFFFHFFFF\nFFFFFHFF\nFFFHFFFF\nFHHFFFHF\nFHFFHFHF\n"
      "FFFHFFFG\n");
  // state = row * ncols + col: (2, 3) is the first hole.
  EXPECT_EQ(BuildFrozenLake(map).grid()->cell_of_state(2 * 8 + 3), 'H');
  EXPECT_EQ(map.start_state(), 0);
}

TEST(FrozenLakeMapsTest, FourByFourIsTheClassicMap) {
  const LakeMap map = FrozenLake4x4Map();
  EXPECT_EQ(map.rows, 4);
  EXPECT_EQ(map.cols, 4);
  EXPECT_EQ(map.ToText(), "SFFF\nFHFH\nFFFH\nHFFG\n");
}

// ---------------------------------------------------------------------------------
// The dense and sampled views on the lake, against the rules.

TEST(FrozenLakeViewsTest, DenseExportOfTheFourByFourFollowsTheRules) {
  const LakeMap map = FrozenLake4x4Map();
  const Mdp mdp = BuildFrozenLake(map);
  const DenseTransitions t = mdp.ToDense();
  for (int s = 0; s < 16; ++s) {
    for (int a = 0; a < 4; ++a) {
      const auto rule = RuleRow(map, FrozenLakeDynamics{}, s, a);
      for (int next = 0; next < 16; ++next) {
        double expected = 0.0;
        if (map.cells[s] == 'G') {
          expected =
              next == s ? 1.0 : 0.0;  // the skeleton's absorbing self-loop
        } else if (rule.count(next)) {
          expected = rule.at(next).probability;
        }
        EXPECT_NEAR(t(s, a, next), expected, kRuleTolerance)
            << "s " << s << " a " << a << " s' " << next;
      }
    }
  }
}

struct LakeStepCase {
  int s;
  int a;
  const char* what;
};

class FrozenLakeStepTest : public ::testing::TestWithParam<LakeStepCase> {};

// N = 200000 seeded draws; each frequency within 5 standard errors
// sqrt(p(1-p)/N) of the rule's p. A correct sampler fails one such check with
// probability ~5.7e-7 (normal tail at 5 sigma), so the dozen checks here have a
// false-alarm chance below 1e-5; the seed is fixed, so the run is
// deterministic.
TEST_P(FrozenLakeStepTest,
       FrequenciesAndRewardsFollowTheRulesOnTheEightByEight) {
  constexpr int kDraws = 200000;
  const LakeMap map = FrozenLake8x8Map();
  const Mdp mdp = BuildFrozenLake(map);
  const auto rule =
      RuleRow(map, FrozenLakeDynamics{}, GetParam().s, GetParam().a);
  Rng rng(1234 + GetParam().s);
  std::map<int, int> count;
  for (int i = 0; i < kDraws; ++i) {
    const Outcome o = mdp.Step(GetParam().s, GetParam().a, rng);
    ASSERT_TRUE(rule.count(o.next_state))
        << "impossible next state " << o.next_state;
    ASSERT_EQ(o.reward, rule.at(o.next_state).reward);
    ASSERT_EQ(o.done, map.cells[o.next_state] == 'G');
    ++count[o.next_state];
  }
  for (const auto& [next, pr] : rule) {
    const double p = pr.probability;
    EXPECT_NEAR(static_cast<double>(count[next]) / kDraws, p,
                5.0 * std::sqrt(p * (1.0 - p) / kDraws))
        << "next state " << next;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cells, FrozenLakeStepTest,
    ::testing::Values(LakeStepCase{0, kLeft, "CornerLeft"},
                      LakeStepCase{27, kUp, "InteriorUp"},
                      LakeStepCase{59, kDown, "EdgeHoleBump"},
                      LakeStepCase{62, kRight, "IntoTheGoal"}),
    [](const auto& info) { return std::string(info.param.what); });

TEST(FrozenLakeViewsTest, StepFromTheGoalStaysWithRewardZero) {
  const Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  Rng rng(3);
  const Outcome o = mdp.Step(63, kLeft, rng);
  EXPECT_EQ(o.next_state, 63);
  EXPECT_EQ(o.reward, 0.0);
  EXPECT_TRUE(o.done);
}

// ---------------------------------------------------------------------------------
// Termination analysis on the lake.

TEST(FrozenLakeAnalysisTest, CourseLakesDoNotTerminateUnderEveryPolicy) {
  // Holes are not terminal: a policy can stay in a hole (or anywhere away from
  // G) forever, e.g. bumping into a wall.
  EXPECT_FALSE(EveryPolicyTerminates(BuildFrozenLake(FrozenLake8x8Map())));
  EXPECT_FALSE(EveryPolicyTerminates(BuildFrozenLake(FrozenLake4x4Map())));
}

// With holes terminal one might expect every policy to end. It does not: on
// both maps the top row has no hole or goal, and "up" keeps every outcome in
// the top row (up bumps the wall, left/right slide along it or bump a side
// wall). So the top row is a set X closed under some action, and "always up"
// never terminates.
TEST(FrozenLakeAnalysisTest,
     HolesTerminalStillAllowsWalkingAlongTheTopWallForever) {
  FrozenLakeDynamics holes_terminal;
  holes_terminal.holes_terminal = true;
  for (const LakeMap& map : {FrozenLake8x8Map(), FrozenLake4x4Map()}) {
    const Mdp mdp = BuildFrozenLake(map, holes_terminal);
    // The witness, checked on the model.
    for (int s = 0; s < map.cols; ++s) {
      ASSERT_FALSE(mdp.is_terminal(s));
      for (const auto& [next, pr] : StoredRow(mdp, s, kUp)) {
        EXPECT_LT(next, map.cols) << "up from " << s << " leaves the top row";
      }
    }
    EXPECT_FALSE(EveryPolicyTerminates(mdp));
  }
}

TEST(FrozenLakeAnalysisTest, ALakeWhereEveryMoveCanReachTheGoalTerminates) {
  // SG / GG: from S every action has an outcome in a goal (right and down are
  // G; left and up bump, but each has a perpendicular slip into G).
  const Mdp mdp = BuildFrozenLake(LakeMap::FromRows({"SG", "GG"}));
  EXPECT_TRUE(EveryPolicyTerminates(mdp));
  EXPECT_NO_THROW(CheckDiscount(mdp, 1.0));
}

TEST(FrozenLakeAnalysisTest, GammaOneIsRefusedOnTheEightByEight) {
  EXPECT_THAT([] { CheckDiscount(BuildFrozenLake(FrozenLake8x8Map()), 1.0); },
              ::testing::ThrowsMessage<InvalidInput>(HasSubstr("gamma = 1")));
  EXPECT_NO_THROW(CheckDiscount(BuildFrozenLake(FrozenLake8x8Map()), 0.9));
}

// ---------------------------------------------------------------------------------
// Parsing.

TEST(LakeMapParseTest, CommentsBlankLinesSpacesTabsAndCrlfAreIgnored) {
  const LakeMap map = LakeMap::Parse(
      "# a lake\r\n\r\n  S F H  # first row\r\nF\tF G\r\n\n# trailing "
      "comment\n",
      "lake.txt");
  EXPECT_EQ(map.rows, 2);
  EXPECT_EQ(map.cols, 3);
  EXPECT_THAT(map.cells, ElementsAre('S', 'F', 'H', 'F', 'F', 'G'));
}

// Windows editors begin a UTF-8 file with a byte order mark; it is no cell and
// takes no column.
TEST(LakeMapParseTest, AByteOrderMarkIsSkipped) {
  const LakeMap map = LakeMap::Parse("\xEF\xBB\xBFSFH\r\nFFG\r\n", "lake.txt");
  EXPECT_EQ(map.rows, 2);
  EXPECT_EQ(map.cols, 3);
  EXPECT_THAT(map.cells, ElementsAre('S', 'F', 'H', 'F', 'F', 'G'));
  EXPECT_THAT([] { LakeMap::Parse("\xEF\xBB\xBFSFX\nFFG\n", "lake.txt"); },
              ::testing::ThrowsMessage<InvalidInput>(
                  ::testing::StartsWith("lake.txt:1:3: unknown cell 'X'")));
  // Only at the start: elsewhere its bytes are no cells.
  EXPECT_THROW(LakeMap::Parse("SFH\n\xEF\xBB\xBF"
                              "FFG\n",
                              "lake.txt"),
               InvalidInput);
}

TEST(LakeMapParseTest, RectangularMapsAndNoFinalNewline) {
  const LakeMap map = LakeMap::Parse("SFFFF\nFHFHF\nFFFFG", "lake.txt");
  EXPECT_EQ(map.rows, 3);
  EXPECT_EQ(map.cols, 5);
  EXPECT_EQ(map.cell(1, 3), 'H');
  EXPECT_EQ(map.num_cells(), 15);
  // ToText writes what Parse reads.
  const LakeMap again = LakeMap::Parse(map.ToText(), "again");
  EXPECT_EQ(again.rows, 3);
  EXPECT_EQ(again.cols, 5);
  EXPECT_EQ(again.cells, map.cells);
}

TEST(LakeMapParseTest, StartNeedNotBeInTheCorner) {
  const LakeMap map = LakeMap::FromRows({"FFG", "FSF"});
  EXPECT_EQ(map.start_state(), 4);  // row 1, col 1
}

TEST(LakeMapParseTest, ReadsAFileWithCrlfLineEnds) {
  const std::string path = ::testing::TempDir() + "frozen_lake_test_crlf.txt";
  {
    std::ofstream out(path, std::ios::binary);
    out << "# written by frozen_lake_test\r\nSFH\r\nFFG\r\n";
  }
  const LakeMap map = LakeMap::FromFile(path);
  EXPECT_EQ(map.rows, 2);
  EXPECT_EQ(map.cols, 3);
  EXPECT_THAT(map.cells, ElementsAre('S', 'F', 'H', 'F', 'F', 'G'));
  std::remove(path.c_str());
}

TEST(LakeMapParseTest, MissingFileNamesThePath) {
  const std::string path =
      ::testing::TempDir() + "no-such-dir/no-such-lake.txt";
  EXPECT_THAT([&] { LakeMap::FromFile(path); },
              ::testing::ThrowsMessage<InvalidInput>(
                  ::testing::AllOf(HasSubstr(path), HasSubstr("cannot open"))));
}

// frozen_lake.h: "a missing or unreadable file names the path and why". A
// directory opens as a stream on Linux but cannot be read; that is not an empty
// map.
TEST(LakeMapParseTest, UnreadableFileNamesThePathAndWhy) {
  const std::string path = ::testing::TempDir();  // a directory
  EXPECT_THAT([&] { LakeMap::FromFile(path); },
              ::testing::ThrowsMessage<InvalidInput>(::testing::AllOf(
                  HasSubstr(path), HasSubstr("cannot"),
                  ::testing::Not(HasSubstr("the map has no rows")))));
}

TEST(LakeMapParseTest, A2048By2048MapParses) {
  constexpr int n = 2048;
  std::string text;
  text.reserve(static_cast<size_t>(n) * (n + 1));
  int holes = 0;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      char cell = (r * 7 + c * 13) % 11 == 0 ? 'H' : 'F';
      if (r == 0 && c == 0) cell = 'S';
      if (r == n - 1 && c == n - 1) cell = 'G';
      holes += cell == 'H';
      text.push_back(cell);
    }
    text.push_back('\n');
  }
  const auto start = std::chrono::steady_clock::now();
  const LakeMap map = LakeMap::Parse(text, "big.txt");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  EXPECT_EQ(map.rows, n);
  EXPECT_EQ(map.cols, n);
  ASSERT_EQ(map.cells.size(), static_cast<size_t>(n) * n);
  EXPECT_EQ(map.cell(0, 0), 'S');
  EXPECT_EQ(map.cell(n - 1, n - 1), 'G');
  EXPECT_EQ(std::count(map.cells.begin(), map.cells.end(), 'H'), holes);
  EXPECT_EQ(map.ToText(), text);
  // 4 Mi cells: a linear parser takes tens of milliseconds; a few seconds would
  // mean something quadratic.
  EXPECT_LT(seconds, 3.0);
}

struct ParseErrorCase {
  std::string name;
  std::string text;
  std::vector<std::string> message_parts;
};

std::ostream& operator<<(std::ostream& os, const ParseErrorCase& c) {
  return os << c.name;
}

std::vector<ParseErrorCase> ParseErrorCases() {
  return {
      {"UnknownCell",
       "SFFF\nFFFF\nFFFX\nFFFG\n",
       {"lake.txt:3:4: unknown cell 'X' (expected S, F, H or G)"}},
      // Columns count characters of the line as written, spaces included.
      {"UnknownCellAfterSpaces",
       "S F F\nF x G\n",
       {"lake.txt:2:3: unknown cell 'x'"}},
      {"UnknownCellAfterCrlfLines",
       "SFF\r\nFFF\r\nFF?G\r\n",
       {"lake.txt:3:3: unknown cell '?'"}},
      {"NonPrintableByte",
       std::string("SF\x01G\n", 5),
       {"lake.txt:1:3: unknown cell byte 0x01"}},
      {"ShortRow",
       "SFF\nFF\nFFG\n",
       {"lake.txt:2:3: row ends after 2 cells but the first row (line 1) has "
        "3"}},
      {"LongRowAfterComments",
       "# c\n\nSFF\nFFFF\nFFG\n",
       {"lake.txt:4:4: row is longer than the first row (line 3), which has 3 "
        "cells"}},
      {"NoStart",
       "FFF\nFFG\n",
       {"lake.txt: the map needs exactly one start cell 'S', found none"}},
      {"TwoStarts",
       "SFF\nFSG\n",
       {"lake.txt:2:2: a second start cell 'S' (the first is at 1:1)"}},
      {"NoGoal",
       "SFF\nFFF\n",
       {"lake.txt: the map needs at least one goal cell 'G'"}},
      {"EmptyFile", "", {"lake.txt: the map has no rows"}},
      {"OnlyCommentsAndBlanks",
       "# nothing\n\n   \n\t\n",
       {"lake.txt: the map has no rows"}},
  };
}

class LakeMapParseErrorTest : public ::testing::TestWithParam<ParseErrorCase> {
};

TEST_P(LakeMapParseErrorTest, ThrowsInvalidInputWithThePlace) {
  try {
    LakeMap::Parse(GetParam().text, "lake.txt");
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    for (const std::string& part : GetParam().message_parts) {
      EXPECT_THAT(e.what(), HasSubstr(part));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, LakeMapParseErrorTest,
                         ::testing::ValuesIn(ParseErrorCases()),
                         [](const auto& info) { return info.param.name; });

// ---------------------------------------------------------------------------------
// Random maps.

// 4-neighbour reachability from S to a G over non-hole cells, written here so
// that the library's GoalReachableAvoidingHoles is not its own oracle.
bool PathExists(const LakeMap& map) {
  std::vector<bool> seen(map.cells.size(), false);
  std::vector<int> queue;
  for (int s = 0; s < map.num_cells(); ++s) {
    if (map.cells[s] == 'S') {
      queue.push_back(s);
      seen[s] = true;
    }
  }
  for (size_t head = 0; head < queue.size(); ++head) {
    const int s = queue[head];
    if (map.cells[s] == 'G') return true;
    for (const Step2D& m : kMoves) {
      const int r = s / map.cols + m.drow, c = s % map.cols + m.dcol;
      if (r < 0 || r >= map.rows || c < 0 || c >= map.cols) continue;
      const int next = r * map.cols + c;
      if (!seen[next] && map.cells[next] != 'H') {
        seen[next] = true;
        queue.push_back(next);
      }
    }
  }
  return false;
}

TEST(GoalReachableTest, AgreesWithAnIndependentSearch) {
  EXPECT_FALSE(GoalReachableAvoidingHoles(LakeMap::FromRows({"SH", "HG"})));
  EXPECT_TRUE(GoalReachableAvoidingHoles(LakeMap::FromRows(
      {"SFFFF", "HHHHF", "FFFFF", "FHHHH", "FFFFG"})));  // a snake
  EXPECT_FALSE(GoalReachableAvoidingHoles(
      LakeMap::FromRows({"SFFFF", "HHHHF", "FFFFF", "HHHHH", "FFFFG"})));
  // Unconditioned random maps (no redraws), both answers well represented.
  Rng rng(8);
  int reachable = 0, unreachable = 0;
  for (int i = 0; i < 300; ++i) {
    LakeMap map;
    map.rows = 6;
    map.cols = 7;
    for (int k = 0; k < 42; ++k)
      map.cells.push_back(UniformDouble(rng) < 0.4 ? 'H' : 'F');
    map.cells[UniformIndex(rng, 42)] = 'S';
    int goal = static_cast<int>(UniformIndex(rng, 42));
    while (map.cells[goal] == 'S') goal = (goal + 1) % 42;
    map.cells[goal] = 'G';
    const bool expected = PathExists(map);
    ASSERT_EQ(GoalReachableAvoidingHoles(map), expected) << map.ToText();
    (expected ? reachable : unreachable)++;
  }
  EXPECT_GE(reachable, 30);
  EXPECT_GE(unreachable, 30);
}

TEST(RandomLakeMapTest, AlwaysSolvableWithStartAndGoalInTheCorners) {
  const std::pair<int, int> sizes[] = {{1, 2}, {2, 2},   {3, 7},
                                       {8, 8}, {16, 16}, {30, 10}};
  for (const auto& [rows, cols] : sizes) {
    for (double p : {0.1, 0.3, 0.5}) {
      for (uint64_t seed = 0; seed < 20; ++seed) {
        const LakeMap map = RandomLakeMap(rows, cols, p, seed);
        ASSERT_EQ(map.rows, rows);
        ASSERT_EQ(map.cols, cols);
        ASSERT_EQ(map.cells.size(), static_cast<size_t>(rows * cols));
        EXPECT_EQ(map.cells.front(), 'S');
        EXPECT_EQ(map.cells.back(), 'G');
        for (size_t k = 1; k + 1 < map.cells.size(); ++k) {
          ASSERT_TRUE(map.cells[k] == 'F' || map.cells[k] == 'H')
              << map.ToText();
        }
        ASSERT_TRUE(PathExists(map))
            << rows << "x" << cols << " p " << p << " seed " << seed << "\n"
            << map.ToText();
      }
    }
  }
}

TEST(RandomLakeMapTest, SameSeedSameMapOtherSeedOtherMap) {
  EXPECT_EQ(RandomLakeMap(8, 8, 0.2, 7).cells,
            RandomLakeMap(8, 8, 0.2, 7).cells);
  // 62 free cells, each a hole w.p. 0.2: two independent maps coincide with
  // probability (0.8^2 + 0.2^2)^62 ~ 4e-11.
  EXPECT_NE(RandomLakeMap(8, 8, 0.2, 7).cells,
            RandomLakeMap(8, 8, 0.2, 8).cells);
}

TEST(RandomLakeMapTest, HoleFractionIsNearTheHoleProbability) {
  // 200x200: N = 39998 cells drawn (S and G are fixed). The hole count is
  // Binomial(N, p); 5 standard errors sqrt(p(1-p)/N) = 0.01 at p = 0.2 (false
  // alarm ~6e-7). Redrawing until solvable conditions on S and G not being
  // walled in, which touches a handful of cells: a bias of order 1e-4, well
  // inside.
  constexpr double p = 0.2;
  const LakeMap map = RandomLakeMap(200, 200, p, 99);
  const double n = 200.0 * 200.0 - 2.0;
  const double holes = std::count(map.cells.begin(), map.cells.end(), 'H');
  EXPECT_NEAR(holes / n, p, 5.0 * std::sqrt(p * (1 - p) / n));
}

TEST(RandomLakeMapTest, ImpossibleHoleProbabilityAsksToLowerIt) {
  EXPECT_THAT([] { RandomLakeMap(50, 50, 0.99, 1); },
              ::testing::ThrowsMessage<InvalidInput>(
                  HasSubstr("lower the hole probability")));
}

TEST(RandomLakeMapTest, InvalidArgumentsAreRefused) {
  using ::testing::ThrowsMessage;
  EXPECT_THAT(
      [] { RandomLakeMap(1, 1, 0.1, 1); },
      ThrowsMessage<InvalidInput>(HasSubstr("at least 2 cells, got 1x1")));
  EXPECT_THAT([] { RandomLakeMap(0, 5, 0.1, 1); },
              ThrowsMessage<InvalidInput>(HasSubstr("at least 2 cells")));
  for (double p : {-0.1, 1.0, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THAT([p] { RandomLakeMap(4, 4, p, 1); },
                ThrowsMessage<InvalidInput>(
                    HasSubstr("hole probability must be in [0, 1)")))
        << "p " << p;
  }
}

}  // namespace
}  // namespace bellman
