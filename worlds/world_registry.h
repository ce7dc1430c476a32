#ifndef BELLMAN_WORLDS_WORLD_REGISTRY_H_
#define BELLMAN_WORLDS_WORLD_REGISTRY_H_

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/mdp/mdp.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {

// What the command line can say about how any named world behaves. Worlds read
// the parts that concern them.
struct WorldSettings {
  FrozenLakeDynamics lake;
};

// A named world: anything that can describe itself in one line and build an
// Mdp.
struct World {
  std::string name;
  std::string description;
  std::function<Mdp(const WorldSettings&)> build;
  // Lake worlds also give their map (for drawing and `bellman map`); empty
  // otherwise.
  std::function<LakeMap()> lake_map;
};

// A lake world: builds `map()` with the settings' lake dynamics.
World LakeWorld(std::string name, std::string description, LakeMap (*map)());

// The built-in worlds, in the order `bellman worlds` lists them. Adding one is
// a file with its builder and one line in world_registry.cc.
const std::vector<World>& BuiltinWorlds();

// The names of BuiltinWorlds(), in order.
std::vector<std::string> BuiltinWorldNames();

// Throws InvalidInput naming the valid worlds when `name` is not one of them.
const World& FindWorld(std::string_view name);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_WORLD_REGISTRY_H_
