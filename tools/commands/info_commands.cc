#include <nlohmann/json.hpp>

#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/worlds/world_registry.h"

namespace bellman {
namespace po = boost::program_options;

int RunWorlds(const std::vector<std::string>& args) {
  OutputOptions output;
  po::options_description options = OptionGroup("");
  options.add(ListingOutputDescription(output));
  po::variables_map variables;
  if (!ParseSubcommand(
          args, options, "Usage: bellman worlds [options]",
          "Lists the built-in worlds that --world accepts, and the options "
          "of each.",
          variables)) {
    return kExitOk;
  }
  CheckOutputFormat(output);
  std::string text;
  if (output.format == "json") {
    nlohmann::json worlds = nlohmann::json::array();
    for (const World& world : BuiltinWorlds()) {
      nlohmann::json parameters = nlohmann::json::array();
      for (const Parameter& parameter : world.parameters) {
        parameters.push_back({{"name", parameter.name},
                              {"type", parameter.TypeName()},
                              {"default", parameter.DefaultText()},
                              {"help", parameter.help}});
      }
      worlds.push_back({{"name", world.name},
                        {"description", world.description},
                        {"options", parameters}});
    }
    text = nlohmann::json({{"worlds", worlds}}).dump(2) + "\n";
  } else {
    for (const World& world : BuiltinWorlds()) {
      text += internal::StrFormat("%-16s %s\n", world.name.c_str(),
                                  world.description.c_str());
      for (const Parameter& parameter : world.parameters) {
        text += internal::StrFormat(
            "  --%s %s (default %s): %s\n", parameter.name.c_str(),
            parameter.TypeName().c_str(), parameter.DefaultText().c_str(),
            parameter.help.c_str());
      }
    }
  }
  WriteOutput("--output", output.output, text);
  return kExitOk;
}

int RunMap(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  std::string output_file;
  po::options_description options = OptionGroup("");
  options.add(LakeSourceDescription(source));
  po::options_description file = OptionGroup("Output");
  file.add_options()("output,o", po::value(&output_file)->value_name("FILE"),
                     "write the map to FILE (complete or not at all) instead "
                     "of standard output");
  options.add(file);
  po::variables_map variables;
  if (!ParseSubcommand(
          args, options, "Usage: bellman map [options]",
          "Writes a lake map as text (rows of S F H G), the format --map "
          "reads:\na built-in lake, a random one, or a map file "
          "normalised.",
          variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  OutputFiles outputs;
  outputs.Add("--output", output_file);
  outputs.Set("--output", LoadLakeMap(source).ToText());
  outputs.Write();
  return kExitOk;
}

}  // namespace bellman
