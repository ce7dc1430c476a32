#include "tools/model_source.h"

#include <unistd.h>

#include <iostream>
#include <vector>

#include "mdp/analysis.h"
#include "mdp/error.h"
#include "mdp/stopwatch.h"
#include "mdp/strings.h"
#include "tools/command_line.h"
#include "tools/progress.h"
#include "worlds/mdp_json.h"
#include "worlds/world_registry.h"

namespace bellman {
namespace po = boost::program_options;

namespace {

const char* const kSourceOptions[] = {"world", "map", "mdp", "gym",
                                      "random-size"};
const char* const kLakeOptions[] = {"success-probability", "reward-start",
                                    "reward-frozen",       "reward-hole",
                                    "reward-goal",         "holes-terminal"};
const char* const kRandomOptions[] = {"hole-probability", "map-seed"};

bool Given(const po::variables_map& variables, const char* name) {
  return variables.count(name) > 0 && !variables[name].defaulted();
}

std::string FormatBytes(double bytes) {
  const char* const units[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  int unit = 0;
  while (bytes >= 1000.0 && unit + 1 < static_cast<int>(std::size(units))) {
    bytes /= 1000.0;
    ++unit;
  }
  return StrFormat("%.3g %s", bytes, units[unit]);
}

// Refuses a rows x cols lake whose model would not fit in physical memory,
// before anything of that size is allocated. `what` names the source.
void CheckLakeFitsInMemory(int64_t rows, int64_t cols,
                           const std::string& what) {
  const double needed =
      static_cast<double>(rows) * static_cast<double>(cols) * kLakeBytesPerCell;
  const double physical = static_cast<double>(sysconf(_SC_PHYS_PAGES)) *
                          static_cast<double>(sysconf(_SC_PAGESIZE));
  if (physical > 0.0 && needed > physical) {
    throw InvalidInput(StrFormat(
        "%s: a %lld x %lld lake needs about %s of memory to build and solve, "
        "more than this machine has (%s)",
        what.c_str(), static_cast<long long>(rows),
        static_cast<long long>(cols), FormatBytes(needed).c_str(),
        FormatBytes(physical).c_str()));
  }
}

// Boost reads "-1" into an unsigned integer as 2^64 - 1; a seed is parsed here
// instead, so that a negative one is refused rather than wrapped.

void CheckRandomSize(int random_size) {
  if (random_size < 2) {
    throw InvalidInput(
        StrFormat("--random-size must be at least 2, got %d", random_size));
  }
}

// The warning of LoadModel's contract, or nothing.
void WarnIfNoGoalReachable(const LoadedModel& model) {
  const Mdp& mdp = model.mdp;
  const std::optional<GridLayout>& grid = mdp.grid();
  const auto is_goal = [&](int s) {
    return grid ? grid->cells[s] == 'G' : mdp.is_terminal(s);
  };
  bool has_goal = false;
  for (int s = 0; s < mdp.num_states() && !has_goal; ++s) {
    has_goal = is_goal(s);
  }
  if (!has_goal) return;
  const std::vector<uint8_t> reached = ReachableFromStart(mdp);
  for (int s = 0; s < mdp.num_states(); ++s) {
    if (reached[s] && is_goal(s)) return;
  }
  ClearProgressForWarning();
  std::cerr << "bellman: warning: " << model.name
            << (grid ? ": no goal G can be reached from the start S"
                     : ": no terminal state can be reached from the start "
                       "distribution")
            << "; the values count only the rewards on the way\n";
}

// The lake sources: what `bellman map` takes, and the first part of a model.
void AddLakeSources(po::options_description& group,
                    ModelSourceOptions& options) {
  group.add_options()(
      "world", po::value(&options.world)->default_value(options.world),
      ("a built-in world: " + JoinNames(BuiltinWorldNames()) +
       " (see `bellman worlds`)")
          .c_str())("map", po::value(&options.map_file)->value_name("FILE"),
                    "a lake map file: rows of S F H G, '#' starts a comment")(
      "random-size", po::value(&options.random_size)->value_name("N"),
      "a random N x N lake, S top-left, G bottom-right, redrawn until "
      "solvable")("hole-probability",
                  po::value(&options.hole_probability)
                      ->default_value(options.hole_probability,
                                      FormatNumber(options.hole_probability)),
                  "random lakes: probability that a cell is a hole")(
      "map-seed", SeedValue(&options.seed, "map-seed"),
      "random lakes: seed of the map");
}

}  // namespace

po::options_description LakeSourceDescription(ModelSourceOptions& options) {
  po::options_description lake = OptionGroup("Lake (choose one source)");
  AddLakeSources(lake, options);
  return lake;
}

po::options_description ModelSourceDescription(ModelSourceOptions& options) {
  po::options_description model = OptionGroup("Model (choose one source)");
  AddLakeSources(model, options);
  model.add_options()(
      "mdp", po::value(&options.mdp_file)->value_name("FILE.json"),
      "any finite MDP in Bellman's JSON format (README: 'MDP files')")(
      "gym", po::value(&options.gym_file)->value_name("FILE.json"),
      "a Gymnasium P table dumped to JSON: {\"s\": {\"a\": [[p, s', r, done], "
      "...]}}")("row-sum-tolerance",
                po::value(&options.row_sum_tolerance)
                    ->default_value(options.row_sum_tolerance,
                                    FormatNumber(options.row_sum_tolerance)),
                "MDP and Gym files: accepted |sum of a row - 1|");
  po::options_description lake =
      OptionGroup("Lake dynamics (built-in lakes, maps, random lakes)");
  lake.add_options()(
      "success-probability",
      po::value(&options.lake.success_probability)
          ->default_value(options.lake.success_probability,
                          FormatNumber(options.lake.success_probability)),
      "probability of moving as intended; each perpendicular side gets (1 - "
      "p)/2 "
      "(Gymnasium's slippery lake: 0.333333333333)")(
      "reward-start",
      po::value(&options.lake.reward_start)
          ->default_value(options.lake.reward_start,
                          FormatNumber(options.lake.reward_start)),
      "reward for entering S")(
      "reward-frozen",
      po::value(&options.lake.reward_frozen)
          ->default_value(options.lake.reward_frozen,
                          FormatNumber(options.lake.reward_frozen)),
      "reward for entering F")(
      "reward-hole",
      po::value(&options.lake.reward_hole)
          ->default_value(options.lake.reward_hole,
                          FormatNumber(options.lake.reward_hole)),
      "reward for entering H (a wall bump inside a hole pays it again)")(
      "reward-goal",
      po::value(&options.lake.reward_goal)
          ->default_value(options.lake.reward_goal,
                          FormatNumber(options.lake.reward_goal)),
      "reward for entering G")("holes-terminal",
                               po::bool_switch(&options.lake.holes_terminal),
                               "make holes terminal like goals (Gymnasium's "
                               "rule; the course's holes are not)");
  model.add(lake);
  return model;
}

void CheckModelSource(const po::variables_map& variables) {
  std::vector<std::string> chosen;
  for (const char* name : kSourceOptions) {
    if (Given(variables, name)) chosen.push_back(std::string("--") + name);
  }
  if (chosen.size() > 1) {
    throw InvalidInput("choose one model source, not " + chosen[0] + " and " +
                       chosen[1]);
  }
  // 0 is how the options say "no random lake", so a 0 given must be refused
  // here, or it would quietly mean the default world.
  if (Given(variables, "random-size")) {
    CheckRandomSize(variables["random-size"].as<int>());
  }
  const bool file_model = Given(variables, "mdp") || Given(variables, "gym");
  for (const char* name : kLakeOptions) {
    if (file_model && Given(variables, name)) {
      throw InvalidInput(std::string("--") + name +
                         " applies to lakes, not to --mdp or --gym files");
    }
  }
  for (const char* name : kRandomOptions) {
    if (!Given(variables, "random-size") && Given(variables, name)) {
      throw InvalidInput(std::string("--") + name +
                         " applies only with --random-size");
    }
  }
  if (Given(variables, "row-sum-tolerance") && !file_model) {
    throw InvalidInput(
        "--row-sum-tolerance applies only to --mdp and --gym files");
  }
}

LakeMap LoadLakeMap(const ModelSourceOptions& options) {
  if (!options.mdp_file.empty() || !options.gym_file.empty()) {
    throw InvalidInput(
        "this command needs a lake (--world, --map or --random-size)");
  }
  if (!options.map_file.empty()) return LakeMap::FromFile(options.map_file);
  if (options.random_size != 0) {
    CheckRandomSize(options.random_size);
    return RandomLakeMap(options.random_size, options.random_size,
                         options.hole_probability, options.seed);
  }
  const World& world = FindWorld(options.world);
  if (!world.lake_map) {
    throw InvalidInput("world '" + world.name +
                       "' is not a lake and has no map");
  }
  return world.lake_map();
}

LoadedModel LoadModel(const ModelSourceOptions& options) {
  const Stopwatch stopwatch;
  auto loaded = [&](Mdp mdp, std::string name) {
    LoadedModel model{std::move(mdp), std::move(name), stopwatch.Seconds()};
    WarnIfNoGoalReachable(model);
    return model;
  };
  if (!options.mdp_file.empty()) {
    return loaded(ReadMdpJson(options.mdp_file, options.row_sum_tolerance),
                  options.mdp_file);
  }
  if (!options.gym_file.empty()) {
    return loaded(ReadGymJson(options.gym_file, options.row_sum_tolerance),
                  options.gym_file);
  }
  if (!options.map_file.empty()) {
    const LakeMap map = LakeMap::FromFile(options.map_file);
    CheckLakeFitsInMemory(map.rows, map.cols, options.map_file);
    return loaded(BuildFrozenLake(map, options.lake), options.map_file);
  }
  if (options.random_size != 0) {
    CheckRandomSize(options.random_size);
    CheckLakeFitsInMemory(options.random_size, options.random_size,
                          StrFormat("--random-size %d", options.random_size));
    return loaded(BuildFrozenLake(LoadLakeMap(options), options.lake),
                  StrFormat("random-lake-%dx%d-p%s-seed%llu",
                            options.random_size, options.random_size,
                            FormatNumber(options.hole_probability).c_str(),
                            static_cast<unsigned long long>(options.seed)));
  }
  const World& world = FindWorld(options.world);
  return loaded(world.build(WorldSettings{options.lake}), world.name);
}

}  // namespace bellman
