#include "bellman/worlds/world_registry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/worlds/frozen_lake.h"
#include "bellman/worlds/lake_sources.h"
#include "bellman/worlds/model_sources.h"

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
  const Mdp mdp = world.Build();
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

// The lake worlds are the course maps, and they honour the options they are
// given.
TEST(WorldRegistryListTest, LakeWorldsAreTheCourseMapsWithTheGivenDynamics) {
  ParameterValues given;
  given.Set("holes-terminal", true);
  given.Set("success-probability", 1.0 / 3.0);
  FrozenLakeDynamics dynamics;
  dynamics.holes_terminal = true;
  dynamics.success_probability = 1.0 / 3.0;
  const std::pair<const char*, LakeMap> lakes[] = {
      {"frozenlake8x8", FrozenLake8x8Map()},
      {"frozenlake4x4", FrozenLake4x4Map()}};
  for (const auto& [name, map] : lakes) {
    const Mdp from_registry = FindWorld(name).Build(given);
    const Mdp direct = BuildFrozenLake(map, dynamics);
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

// The lake's options default to FrozenLakeDynamics' own defaults (the
// course's), field by field.
TEST(WorldRegistryListTest, LakeOptionDefaultsAreTheCourseDynamics) {
  const FrozenLakeDynamics from_options =
      LakeDynamicsFrom(ParameterValues(LakeDynamicsParameters()));
  const FrozenLakeDynamics course;
  EXPECT_EQ(from_options.success_probability, course.success_probability);
  EXPECT_EQ(from_options.reward_start, course.reward_start);
  EXPECT_EQ(from_options.reward_frozen, course.reward_frozen);
  EXPECT_EQ(from_options.reward_hole, course.reward_hole);
  EXPECT_EQ(from_options.reward_goal, course.reward_goal);
  EXPECT_EQ(from_options.holes_terminal, course.holes_terminal);
}

// One command line holds every source's options: a name declared twice
// (by two worlds, or by a world and a lake source) must mean the same
// option, and no option may be a source's choice.
TEST(WorldRegistryListTest, OptionsOfTheSameNameAreDeclaredAlike) {
  std::map<std::string, Parameter> seen;
  std::set<std::string> choices;
  const auto check = [&](const Parameter& parameter, const std::string& where) {
    EXPECT_EQ(choices.count(parameter.name), 0u) << where << parameter.name;
    const auto [known, inserted] = seen.emplace(parameter.name, parameter);
    if (inserted) return;
    EXPECT_EQ(known->second.TypeName(), parameter.TypeName()) << where;
    EXPECT_EQ(known->second.DefaultText(), parameter.DefaultText()) << where;
    EXPECT_EQ(known->second.help, parameter.help) << where;
  };
  for (const ModelSource& source : ModelSources()) {
    EXPECT_TRUE(choices.insert(source.choice.name).second)
        << source.choice.name;
  }
  for (const ModelSource& source : ModelSources()) {
    for (const Parameter& parameter : source.AllOptions()) {
      check(parameter, source.Option() + ": ");
    }
  }
  for (const World& world : BuiltinWorlds()) {
    std::set<std::string> own;
    for (const Parameter& parameter : world.parameters) {
      EXPECT_TRUE(own.insert(parameter.name).second)
          << world.name << ": --" << parameter.name << " twice";
      check(parameter, world.name + ": ");
    }
  }
  // Only the first source, the default, has a default choice.
  for (size_t k = 0; k < ModelSources().size(); ++k) {
    EXPECT_EQ(ModelSources()[k].choice.has_default, k == 0)
        << ModelSources()[k].Option();
  }
}

// The article follows the type's name: "an integer", "a real".
TEST(WorldRegistryListTest, WrongTypeMessageNamesTheDeclaredType) {
  const std::vector<Parameter> declared = {{.name = "steps", .value = 3},
                                           {.name = "slip", .value = 0.5}};
  ParameterValues given;
  given.Set("steps", 2.5);
  EXPECT_THAT([&] { CheckedValues(declared, given, "world 'w'"); },
              ::testing::ThrowsMessage<InvalidInput>(::testing::StrEq(
                  "world 'w': --steps takes an integer value")));
  given = ParameterValues();
  given.Set("slip", 1);
  EXPECT_THAT([&] { CheckedValues(declared, given, "world 'w'"); },
              ::testing::ThrowsMessage<InvalidInput>(
                  ::testing::StrEq("world 'w': --slip takes a real value")));
}

TEST(WorldRegistryListTest, BuildRefusesOptionsTheWorldDoesNotDeclare) {
  ParameterValues given;
  given.Set("slip", 0.1);
  try {
    FindWorld("frozenlake4x4").Build(given);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "world 'frozenlake4x4' has no option --slip");
  }
  given = ParameterValues();
  given.Set("holes-terminal", 1.0);
  try {
    FindWorld("frozenlake4x4").Build(given);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "world 'frozenlake4x4': --holes-terminal takes a flag value");
  }
}

// A declared range admits its ends and refuses what lies outside, NaN
// included.
TEST(ParameterTest, CheckedValuesRefusesNumbersOutsideTheRange) {
  const std::vector<Parameter> parameters = {
      {.name = "slip", .value = 0.1, .help = "h", .min = 0.0, .max = 1.0},
      {.name = "states", .value = 5, .help = "h", .min = 2, .max = 100}};
  for (const double slip : {0.0, 1.0}) {
    ParameterValues given;
    given.Set("slip", slip);
    EXPECT_EQ(CheckedValues(parameters, given, "world 'w'").Real("slip"), slip);
  }
  const std::pair<ParameterValue, const char*> refused[] = {
      {1.5, "world 'w': --slip must be in [0, 1], got 1.5"},
      {std::nan(""), "world 'w': --slip must be in [0, 1], got nan"},
      {-0.25, "world 'w': --slip must be in [0, 1], got -0.25"}};
  for (const auto& [value, message] : refused) {
    ParameterValues given;
    given.Set("slip", value);
    try {
      CheckedValues(parameters, given, "world 'w'");
      ADD_FAILURE() << message;
    } catch (const InvalidInput& e) {
      EXPECT_STREQ(e.what(), message);
    }
  }
  ParameterValues few;
  few.Set("states", 1);
  EXPECT_THROW(CheckedValues(parameters, few, "world 'w'"), InvalidInput);
  // Left out: the default.
  EXPECT_EQ(CheckedValues(parameters, {}, "world 'w'").Integer("states"), 5);
}

// The default source is the first; a source whose choice holds a value is
// chosen over it.
TEST(ModelSourcesTest, ChosenSourceIsTheOneGivenElseTheDefault) {
  ParameterValues values;
  for (const ModelSource& source : ModelSources()) {
    values.Set(source.choice.name, source.choice.value);
  }
  EXPECT_EQ(ChosenSource(values).choice.name, "world");
  values.Set("random-size", 8);
  EXPECT_EQ(ChosenSource(values).choice.name, "random-size");
  values.Set("random-size", 0);
  values.Set("gym", std::string("p.json"));
  EXPECT_EQ(ChosenSource(values).choice.name, "gym");
}

TEST(ModelSourcesTest, JoinWithListsLikeAPerson) {
  EXPECT_EQ(JoinWith({"--mdp"}, "or"), "--mdp");
  EXPECT_EQ(JoinWith({"--mdp", "--gym"}, "and"), "--mdp and --gym");
  EXPECT_EQ(JoinWith({"a", "b", "c"}, "or"), "a, b or c");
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
