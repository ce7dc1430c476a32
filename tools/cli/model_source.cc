#include "bellman/tools/cli/model_source.h"

#include <unistd.h>

#include <iostream>
#include <vector>

#include "bellman/mdp/analysis.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/stopwatch.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/process/progress.h"
#include "bellman/worlds/mdp_json.h"
#include "bellman/worlds/world_registry.h"

namespace bellman {
namespace po = boost::program_options;

namespace {

const char* const kSourceOptions[] = {"world", "map", "mdp", "gym",
                                      "random-size"};
const char* const kLakeOptions[] = {"success-probability", "reward-start",
                                    "reward-frozen",       "reward-hole",
                                    "reward-goal",         "holes-terminal"};
const char* const kRandomOptions[] = {"hole-probability", "map-seed"};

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
      "random-size", IntegerValue(&options.random_size, 2)->value_name("N"),
      "a random N x N lake, S top-left, G bottom-right, redrawn until "
      "solvable")("hole-probability",
                  po::value(&options.hole_probability)
                      ->default_value(options.hole_probability,
                                      FormatNumber(options.hole_probability)),
                  "random lakes: probability that a cell is a hole")(
      "map-seed", SeedValue(&options.seed), "random lakes: seed of the map");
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
  const auto given = [&](const char* name) {
    return GivenOnCommandLine(variables, name);
  };
  std::vector<std::string> chosen;
  for (const char* name : kSourceOptions) {
    if (given(name)) chosen.push_back(std::string("--") + name);
  }
  if (chosen.size() > 1) {
    throw InvalidInput("choose one model source, not " + chosen[0] + " and " +
                       chosen[1]);
  }
  const bool file_model = given("mdp") || given("gym");
  OptionScopes scopes;
  scopes.Restrict({std::begin(kLakeOptions), std::end(kLakeOptions)},
                  "applies to lakes, not to --mdp or --gym files",
                  [&] { return !file_model; });
  scopes.Restrict({std::begin(kRandomOptions), std::end(kRandomOptions)},
                  "applies only with --random-size",
                  [&] { return given("random-size"); });
  scopes.Restrict({"row-sum-tolerance"},
                  "applies only to --mdp and --gym files",
                  [&] { return file_model; });
  scopes.Check(variables);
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
  // The files' sums are checked against --row-sum-tolerance, which the
  // message then names: the model layer knows no options.
  const auto read = [&](auto read_file, const std::string& path) {
    try {
      return read_file(path, options.row_sum_tolerance);
    } catch (const ProbabilitySumError& error) {
      throw InvalidInput(std::string(error.what()) +
                         "; --row-sum-tolerance sets the tolerance");
    }
  };
  if (!options.mdp_file.empty()) {
    return loaded(read(ReadMdpJson, options.mdp_file), options.mdp_file);
  }
  if (!options.gym_file.empty()) {
    return loaded(read(ReadGymJson, options.gym_file), options.gym_file);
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
