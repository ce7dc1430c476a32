#ifndef BELLMAN_TOOLS_CLI_MODEL_SOURCE_H_
#define BELLMAN_TOOLS_CLI_MODEL_SOURCE_H_

#include <boost/program_options.hpp>
#include <cstdint>
#include <string>

#include "bellman/mdp/mdp.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {

// Where a command's MDP comes from: exactly one of a named world, a map file, a
// JSON MDP, a Gymnasium P table, or a random lake; and, for lakes, their
// dynamics.
struct ModelSourceOptions {
  std::string world = "frozenlake8x8";
  std::string map_file;
  std::string mdp_file;
  std::string gym_file;
  int random_size = 0;
  double hole_probability = 0.2;
  uint64_t seed = 1;
  FrozenLakeDynamics lake;
  double row_sum_tolerance = 1e-9;
};

// The options above as a Boost.Program_options group, writing into `options`.
boost::program_options::options_description ModelSourceDescription(
    ModelSourceOptions& options);
// Only the options that choose a lake's map (--world, --map, --random-size and
// its two), for commands that read the map and not the dynamics.
boost::program_options::options_description LakeSourceDescription(
    ModelSourceOptions& options);

// Checks the choices made on the command line (one source only; lake options
// only for lakes). Throws InvalidInput naming the conflicting options.
void CheckModelSource(const boost::program_options::variables_map& variables);

struct LoadedModel {
  Mdp mdp;
  std::string name;  // the world's name, or the file it came from
  double build_seconds = 0.0;
};

// Builds the chosen MDP. Throws InvalidInput on bad files or options, and,
// before allocating it, on a lake whose model would not fit in this machine's
// physical memory (kLakeBytesPerCell; the message says how much it would
// need). Warns on stderr, without failing, when the model has goals (terminal
// states; on a lake, its G cells) but none can be reached from the start: the
// values then only count the rewards on the way, and V = 0 when those are 0.
LoadedModel LoadModel(const ModelSourceOptions& options);

// The lake map the options describe (world, map file or random); for `bellman
// map`. Throws InvalidInput for sources that are not lakes.
LakeMap LoadLakeMap(const ModelSourceOptions& options);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_CLI_MODEL_SOURCE_H_
