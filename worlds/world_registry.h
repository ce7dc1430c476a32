#ifndef BELLMAN_WORLDS_WORLD_REGISTRY_H_
#define BELLMAN_WORLDS_WORLD_REGISTRY_H_

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/mdp/mdp.h"
#include "bellman/worlds/frozen_lake.h"
#include "bellman/worlds/parameters.h"

namespace bellman {

// A named world: anything that can describe itself in one line, declare its
// options and build an Mdp from their values.
struct World {
  std::string name{};
  std::string description{};
  // Its options: the command line offers each as --name beside --world, and
  // `bellman worlds` lists them. Worlds that share an option name declare it
  // alike (the registry's test checks).
  std::vector<Parameter> parameters{};
  // Builds the model from a value for every parameter. A world whose size
  // comes from its options checks it first (CheckFitsInMemory in
  // model_sources.h).
  std::function<Mdp(const ParameterValues&)> build{};
  // Lake worlds also give their map (for drawing and `bellman map`); empty
  // otherwise.
  std::function<LakeMap()> lake_map{};

  // `build` with `given` over the defaults. Throws InvalidInput naming the
  // world and the option for an option it does not declare, a value of
  // another type, or a number outside the declared range.
  Mdp Build(const ParameterValues& given = {}) const;
};

// The built-in worlds, in the order `bellman worlds` lists them. Adding one is
// a file with its builder and one line in world_registry.cc.
const std::vector<World>& BuiltinWorlds();

// The names of BuiltinWorlds(), in order.
std::vector<std::string> BuiltinWorldNames();

// Throws InvalidInput naming the valid worlds when `name` is not one of them.
const World& FindWorld(std::string_view name);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_WORLD_REGISTRY_H_
