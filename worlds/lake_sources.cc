#include "bellman/worlds/lake_sources.h"

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

const FrozenLakeDynamics kCourse;

// Refuses a rows x cols lake whose model would not fit in memory, before
// anything of that size is allocated. `what` names the source.
void CheckLakeFitsInMemory(int64_t rows, int64_t cols,
                           const std::string& what) {
  CheckFitsInMemory(
      static_cast<double>(rows) * static_cast<double>(cols) * kLakeBytesPerCell,
      what,
      internal::StrFormat("a %lld x %lld lake", static_cast<long long>(rows),
                          static_cast<long long>(cols)));
}

int RandomSize(const ParameterValues& values) {
  const int size = values.Integer("random-size");
  if (size < 2) {
    throw InvalidInput(
        internal::StrFormat("--random-size must be at least 2, got %d", size));
  }
  return size;
}

LakeMap RandomMap(const ParameterValues& values) {
  const int size = RandomSize(values);
  return RandomLakeMap(size, size, values.Real("hole-probability"),
                       values.Seed("map-seed"));
}

}  // namespace

const std::vector<Parameter>& LakeDynamicsParameters() {
  static const std::vector<Parameter> parameters = {
      {.name = "success-probability",
       .value = kCourse.success_probability,
       .help = "probability of moving as intended; each perpendicular side "
               "gets (1 - p)/2 (Gymnasium's slippery lake: 0.333333333333)"},
      {.name = "reward-start",
       .value = kCourse.reward_start,
       .help = "reward for entering S"},
      {.name = "reward-frozen",
       .value = kCourse.reward_frozen,
       .help = "reward for entering F"},
      {.name = "reward-hole",
       .value = kCourse.reward_hole,
       .help = "reward for entering H (a wall bump inside a hole pays it "
               "again)"},
      {.name = "reward-goal",
       .value = kCourse.reward_goal,
       .help = "reward for entering G"},
      {.name = "holes-terminal",
       .value = kCourse.holes_terminal,
       .help = "make holes terminal like goals (Gymnasium's rule; the "
               "course's holes are not)"},
  };
  return parameters;
}

FrozenLakeDynamics LakeDynamicsFrom(const ParameterValues& values) {
  FrozenLakeDynamics dynamics;
  dynamics.success_probability = values.Real("success-probability");
  dynamics.reward_start = values.Real("reward-start");
  dynamics.reward_frozen = values.Real("reward-frozen");
  dynamics.reward_hole = values.Real("reward-hole");
  dynamics.reward_goal = values.Real("reward-goal");
  dynamics.holes_terminal = values.Flag("holes-terminal");
  return dynamics;
}

World LakeWorld(std::string name, std::string description, LakeMap (*map)()) {
  return World{.name = std::move(name),
               .description = std::move(description),
               .parameters = LakeDynamicsParameters(),
               .build =
                   [map](const ParameterValues& values) {
                     return BuildFrozenLake(map(), LakeDynamicsFrom(values));
                   },
               .lake_map = map};
}

ModelSource LakeMapFileSource() {
  ModelSource source;
  source.choice = {
      .name = "map",
      .value = std::string(),
      .help = "a lake map file: rows of S F H G, '#' starts a comment",
      .value_name = "FILE",
      .has_default = false};
  source.kind = SourceKind::kLake;
  source.reads_file = true;
  source.lake_map = [](const ParameterValues& values) {
    return LakeMap::FromFile(values.Text("map"));
  };
  source.build = [](const ParameterValues& values) {
    const std::string& path = values.Text("map");
    const LakeMap map = LakeMap::FromFile(path);
    CheckLakeFitsInMemory(map.rows, map.cols, path);
    return BuildFrozenLake(map, LakeDynamicsFrom(values));
  };
  source.model_name = [](const ParameterValues& values) {
    return values.Text("map");
  };
  return source;
}

ModelSource RandomLakeSource() {
  ModelSource source;
  source.choice = {.name = "random-size",
                   .value = 0,
                   .help =
                       "a random N x N lake, S top-left, G bottom-right, "
                       "redrawn until solvable",
                   .value_name = "N",
                   .has_default = false,
                   .min = 2};
  source.kind = SourceKind::kLake;
  source.parameters = {
      {.name = "hole-probability",
       .value = 0.2,
       .help = "random lakes: probability that a cell is a hole"},
      {.name = "map-seed",
       .value = uint64_t{1},
       .help = "random lakes: seed of the map"},
  };
  source.lake_map = RandomMap;
  source.build = [](const ParameterValues& values) {
    // Checked before the map, which is drawn at the full size.
    const int size = RandomSize(values);
    CheckLakeFitsInMemory(size, size,
                          internal::StrFormat("--random-size %d", size));
    return BuildFrozenLake(RandomMap(values), LakeDynamicsFrom(values));
  };
  source.model_name = [](const ParameterValues& values) {
    const int size = values.Integer("random-size");
    return internal::StrFormat(
        "random-lake-%dx%d-p%s-seed%llu", size, size,
        internal::FormatNumber(values.Real("hole-probability")).c_str(),
        static_cast<unsigned long long>(values.Seed("map-seed")));
  };
  return source;
}

}  // namespace bellman
