#include "tools/model_source.h"

#include <vector>

#include "mdp/error.h"
#include "mdp/stopwatch.h"
#include "mdp/strings.h"
#include "tools/command_line.h"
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
const char* const kRandomOptions[] = {"hole-probability", "seed"};

bool Given(const po::variables_map& variables, const char* name) {
  return variables.count(name) > 0 && !variables[name].defaulted();
}

}  // namespace

po::options_description ModelSourceDescription(ModelSourceOptions& options) {
  po::options_description model = OptionGroup("Model (choose one source)");
  model.add_options()(
      "world", po::value(&options.world)->default_value(options.world),
      ("a built-in world: " + JoinNames(BuiltinWorldNames()) +
       " (see `bellman worlds`)")
          .c_str())("map", po::value(&options.map_file)->value_name("FILE"),
                    "a lake map file: rows of S F H G, '#' starts a comment")(
      "mdp", po::value(&options.mdp_file)->value_name("FILE.json"),
      "any finite MDP in Bellman's JSON format (README: 'MDP files')")(
      "gym", po::value(&options.gym_file)->value_name("FILE.json"),
      "a Gymnasium P table dumped to JSON: {\"s\": {\"a\": [[p, s', r, done], "
      "...]}}")("random-size", po::value(&options.random_size)->value_name("N"),
                "a random N x N lake, S top-left, G bottom-right, redrawn "
                "until solvable")(
      "hole-probability",
      po::value(&options.hole_probability)
          ->default_value(options.hole_probability,
                          FormatNumber(options.hole_probability)),
      "random lakes: probability that a cell is a hole")(
      "seed", po::value(&options.seed)->default_value(options.seed),
      "random lakes: seed of the map")(
      "row-sum-tolerance",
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
    if (options.random_size < 2) {
      throw InvalidInput(StrFormat("--random-size must be at least 2, got %d",
                                   options.random_size));
    }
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
    return LoadedModel{std::move(mdp), std::move(name), stopwatch.Seconds()};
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
    return loaded(
        BuildFrozenLake(LakeMap::FromFile(options.map_file), options.lake),
        options.map_file);
  }
  if (options.random_size != 0) {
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
