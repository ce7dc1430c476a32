#ifndef BELLMAN_TOOLS_CLI_MODEL_SOURCE_H_
#define BELLMAN_TOOLS_CLI_MODEL_SOURCE_H_

#include <boost/program_options.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bellman/mdp/mdp.h"
#include "bellman/worlds/frozen_lake.h"
#include "bellman/worlds/parameters.h"

namespace bellman {

// Where a command's MDP comes from: exactly one of the model sources
// (worlds/model_sources.h: a named world, a map file, a random lake, a JSON
// MDP, a Gymnasium P table), and the options of that source and its model.
struct ModelSourceOptions {
  ModelSourceOptions();
  // Every source's choice and every option any source takes, at its default
  // until the command line sets it.
  ParameterValues values;
  // The input files named, as (option, path): "--map", "lake.txt".
  std::vector<std::pair<std::string, std::string>> InputFiles() const;
};

// The options above as Boost.Program_options groups built from the sources'
// table, writing into `options`.
boost::program_options::options_description ModelSourceDescription(
    ModelSourceOptions& options);
// Only the sources that give a lake map, with their own options (--world,
// --map, --random-size and its two), for commands that read the map and not
// the dynamics.
boost::program_options::options_description LakeSourceDescription(
    ModelSourceOptions& options);

// Checks the choices made on the command line: one source only, and every
// option given one that the chosen source (for --world, the chosen world)
// takes. Throws InvalidInput naming the conflicting options and, for a
// world's options, the world.
void CheckModelSource(const boost::program_options::variables_map& variables);

struct LoadedModel {
  Mdp mdp;
  std::string name;  // the world's name, or the file it came from
  double build_seconds = 0.0;
  // The discount the file declares (a Cassandra file's `discount:`), which
  // takes the place of --gamma's default; see DiscountFor.
  std::optional<double> discount;
};

// Builds the chosen MDP. Throws InvalidInput on bad files or options, and,
// before allocating it, on a model that would not fit in this machine's
// physical memory (the message says how much it would need). Warns on
// stderr, without failing, when the model has goals (terminal states; on a
// lake, its G cells) but none can be reached from the start: the values then
// only count the rewards on the way, and V = 0 when those are 0. Prints the
// file reader's warnings (a POMDP's observations ignored, costs negated) the
// same way.
LoadedModel LoadModel(const ModelSourceOptions& options);

// The states an episode aims for: on a grid that declares goal kinds (the
// lake's G), its cells of those kinds; otherwise the terminal states. And
// the same in words: "a goal G", "a terminal state".
std::vector<uint8_t> GoalStates(const Mdp& mdp);
std::string GoalWords(const Mdp& mdp);
// The discount a command uses: --gamma when the command line gives it, else
// the model file's own discount (in [0, 1], which the command then checks as
// it checks --gamma), else `gamma` (the option's default).
double DiscountFor(const boost::program_options::variables_map& variables,
                   const LoadedModel& model, double gamma);
// What the --gamma help of every command that calls DiscountFor adds.
inline constexpr char kFileDiscountHelp[] =
    "; a --mdp file's own discount (cassandra `discount:`, json "
    "\"discount\") replaces the default, and --gamma given wins";

// The lake map the options describe (world, map file or random); for `bellman
// map`. Throws InvalidInput for sources that are not lakes.
LakeMap LoadLakeMap(const ModelSourceOptions& options);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_CLI_MODEL_SOURCE_H_
