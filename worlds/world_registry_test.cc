#include "bellman/worlds/world_registry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

std::vector<std::string> RegisteredWorldNames() {
  std::vector<std::string> names;
  for (const World& world : BuiltinWorlds()) names.push_back(world.name);
  return names;
}

class WorldRegistryTest : public ::testing::TestWithParam<std::string> {};

// Every built-in world describes itself, is found by its name, and builds a
// well-formed MDP: rows that are distributions, a start distribution, terminal
// rows empty.
TEST_P(WorldRegistryTest, BuildsAValidMdpAndDescribesItself) {
  const World& world = FindWorld(GetParam());
  EXPECT_EQ(world.name, GetParam());
  EXPECT_FALSE(world.description.empty());
  const Mdp mdp = world.build(WorldSettings{});
  ASSERT_GT(mdp.num_states(), 0);
  ASSERT_GT(mdp.num_actions(), 0);
  for (int s = 0; s < mdp.num_states(); ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) {
      const int64_t r = mdp.row(s, a);
      double sum = 0.0;
      for (int32_t k = mdp.row_offsets()[r]; k < mdp.row_offsets()[r + 1];
           ++k) {
        sum += mdp.probabilities()[k];
      }
      // Rounding of a handful of additions: 1e-12.
      EXPECT_NEAR(sum, mdp.is_terminal(s) ? 0.0 : 1.0, 1e-12)
          << "state " << s << " action " << a;
    }
  }
  double start = 0.0;
  for (double p : mdp.start_distribution()) start += p;
  EXPECT_NEAR(start, 1.0, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(BuiltinWorlds, WorldRegistryTest,
                         ::testing::ValuesIn(RegisteredWorldNames()),
                         [](const auto& info) { return info.param; });

TEST(WorldRegistryListTest, NamesAreUniqueAndIncludeTheCourseLakes) {
  const std::vector<std::string> names = RegisteredWorldNames();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(),
            names.size());
  EXPECT_THAT(names,
              ::testing::IsSupersetOf({"frozenlake8x8", "frozenlake4x4"}));
}

// The lake worlds are the course maps, and they honour the settings they are
// given.
TEST(WorldRegistryListTest, LakeWorldsAreTheCourseMapsWithTheGivenDynamics) {
  WorldSettings settings;
  settings.lake.holes_terminal = true;
  settings.lake.success_probability = 1.0 / 3.0;
  const std::pair<const char*, LakeMap> lakes[] = {
      {"frozenlake8x8", FrozenLake8x8Map()},
      {"frozenlake4x4", FrozenLake4x4Map()}};
  for (const auto& [name, map] : lakes) {
    const Mdp from_registry = FindWorld(name).build(settings);
    const Mdp direct = BuildFrozenLake(map, settings.lake);
    ASSERT_TRUE(from_registry.grid().has_value()) << name;
    EXPECT_EQ(from_registry.grid()->cells, map.cells) << name;
    const auto as_vector = [](auto span) {
      return std::vector(span.begin(), span.end());
    };
    EXPECT_EQ(as_vector(from_registry.probabilities()),
              as_vector(direct.probabilities()))
        << name;
    EXPECT_EQ(as_vector(from_registry.terminal_flags()),
              as_vector(direct.terminal_flags()))
        << name;
    // Holes and the goal are terminal under these settings.
    int holes_and_goals = 0;
    for (char c : map.cells) holes_and_goals += c == 'H' || c == 'G';
    EXPECT_EQ(from_registry.num_terminal_states(), holes_and_goals) << name;
  }
}

TEST(WorldRegistryListTest, UnknownWorldListsTheAvailableOnes) {
  try {
    FindWorld("frozenlake16x16");
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("'frozenlake16x16'"));
    EXPECT_THAT(e.what(), HasSubstr("frozenlake8x8"));
    for (const std::string& name : RegisteredWorldNames()) {
      EXPECT_THAT(e.what(), HasSubstr(name));
    }
  }
}

}  // namespace
}  // namespace bellman
