#ifndef BELLMAN_WORLDS_LAKE_SOURCES_H_
#define BELLMAN_WORLDS_LAKE_SOURCES_H_

#include <string>
#include <vector>

#include "bellman/worlds/frozen_lake.h"
#include "bellman/worlds/model_sources.h"
#include "bellman/worlds/parameters.h"
#include "bellman/worlds/world_registry.h"

namespace bellman {

// The options of every lake (built-in, map file or random): the fields of
// FrozenLakeDynamics, with its defaults. BuildFrozenLake checks their values.
const std::vector<Parameter>& LakeDynamicsParameters();
// The dynamics that values of LakeDynamicsParameters() describe.
FrozenLakeDynamics LakeDynamicsFrom(const ParameterValues& values);

// A lake world: builds `map()` with the lake dynamics options.
World LakeWorld(std::string name, std::string description, LakeMap (*map)());

// --map FILE: a lake map file, with the lake dynamics.
ModelSource LakeMapFileSource();
// --random-size N, with --hole-probability and --map-seed: a random N x N
// lake (RandomLakeMap), with the lake dynamics.
ModelSource RandomLakeSource();

}  // namespace bellman

#endif  // BELLMAN_WORLDS_LAKE_SOURCES_H_
