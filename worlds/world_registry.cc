#include "bellman/worlds/world_registry.h"

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/worlds/lake_sources.h"
#include "bellman/worlds/russell_norvig.h"

namespace bellman {

Mdp World::Build(const ParameterValues& given) const {
  return build(CheckedValues(parameters, given, "world '" + name + "'"));
}

const std::vector<World>& BuiltinWorlds() {
  static const std::vector<World> worlds = {
      LakeWorld(
          "frozenlake8x8",
          "the course's 8x8 FrozenLake: 10 holes, the goal in the far corner",
          FrozenLake8x8Map),
      LakeWorld("frozenlake4x4", "the classic 4x4 FrozenLake: 4 holes",
                FrozenLake4x4Map),
      RussellNorvigWorld(),
  };
  return worlds;
}

std::vector<std::string> BuiltinWorldNames() {
  std::vector<std::string> names;
  for (const World& world : BuiltinWorlds()) names.push_back(world.name);
  return names;
}

const World& FindWorld(std::string_view name) {
  for (const World& world : BuiltinWorlds()) {
    if (world.name == name) return world;
  }
  throw InvalidInput("unknown world '" + std::string(name) + "'; available: " +
                     internal::JoinNames(BuiltinWorldNames()));
}

}  // namespace bellman
