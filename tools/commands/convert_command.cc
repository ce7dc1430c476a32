#include <boost/program_options.hpp>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/cli/model_source.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/process/atomic_file.h"
#include "bellman/tools/process/progress.h"
#include "bellman/worlds/binary_format.h"
#include "bellman/worlds/cassandra_format.h"
#include "bellman/worlds/csv_format.h"
#include "bellman/worlds/mdp_json.h"
#include "bellman/worlds/model_file.h"
#include "bellman/worlds/petsc_binary.h"

namespace bellman {
namespace po = boost::program_options;

namespace {

constexpr ModelFormat kFormats[] = {ModelFormat::kJson, ModelFormat::kCassandra,
                                    ModelFormat::kCsv, ModelFormat::kBinary,
                                    ModelFormat::kPetsc};
constexpr const char* kFormatList = "json, cassandra, csv, bmdp or petsc";

ModelFormat ParseTargetFormat(const std::string& to,
                              const std::string& output) {
  if (to.empty()) {
    if (output.empty() || output == "-" ||
        output.find('.') == std::string::npos) {
      throw InvalidInput(std::string("--to is needed: ") + kFormatList +
                         " (an --output whose extension is .json, .mdp, "
                         ".pomdp, .csv, .bmdp or .petsc chooses it)");
    }
    return FormatOfPath(output);
  }
  for (const ModelFormat format : kFormats) {
    if (to == FormatName(format)) return format;
  }
  throw InvalidInput(std::string("--to must be ") + kFormatList + ", got '" +
                     to + "'");
}

}  // namespace

int RunConvert(const std::vector<std::string>& args) {
  ModelSourceOptions source;
  std::string to;
  std::string output = "-";
  double gamma = 0.0;
  po::options_description conversion = OptionGroup("Conversion");
  conversion.add_options()(
      "to", po::value(&to)->value_name("FORMAT"),
      "json, cassandra, csv, bmdp or petsc; default: the --output file's "
      "extension")(
      "output,o", po::value(&output)->default_value(output)->value_name("FILE"),
      "the file to write, complete or not at all; - is standard output")(
      "gamma", po::value(&gamma)->value_name("X"),
      "the discount a json, cassandra, bmdp or petsc file declares "
      "(default: the source file's own; cassandra needs one)");
  po::options_description options = OptionGroup("");
  options.add(ModelSourceDescription(source)).add(conversion);
  po::variables_map variables;
  if (!ParseSubcommand(
          args, options,
          "Usage: bellman convert (--mdp FILE | --world NAME | --map FILE | "
          "...) --to FORMAT [--output FILE]",
          "Writes a model in another format, which every command then reads "
          "with --mdp\n(chosen by the extension, in any case). The same MDP "
          "in each:\n\n"
          "json (.json, any other extension):\n"
          "  {\"states\": 2, \"actions\": 1, \"transitions\": [[0, 0, 1, 1.0, "
          "1.0]],\n   \"terminal\": [1], \"start\": [1, 0],\n"
          "   \"state_names\": [\"here\", \"there\"], \"action_names\": "
          "[\"go\"]}\n"
          "cassandra (.mdp, .pomdp; pomdp-solve's format):\n"
          "  discount: 0.9\n  values: reward\n  states: here there\n"
          "  actions: go\n  start: here\n  T: go : here : there 1.0\n"
          "  T: go : there : there 1.0\n  R: go : here : there : * 1.0\n"
          "csv (.csv):\n"
          "  s,a,s',p,r\n  start,here,1\n  here,go,there,1,1\n"
          "bmdp (.bmdp): Bellman's binary format, the model's own arrays, "
          "read whole\n  or in ranges of states (docs/formats.md)\n"
          "petsc (.petsc): PETSc's binary Mat and Vec, STEM.P (P, row s*A + "
          "a) and\n  STEM.r (r(s,a)), beside the JSON sidecar STEM.petsc "
          "that --mdp reads\n\n"
          "A terminal state is listed in json, a self-loop with reward 0 in "
          "cassandra,\nand a state without rows in csv. json (its optional "
          "\"discount\": 0.9),\ncassandra, bmdp and petsc keep a discount; a "
          ".pomdp file's observations are\ndropped (the underlying MDP). A "
          "built-in world or a lake map converts too; its\ngrid is not kept. "
          "The README's 'Worlds and files' has each format in full.",
          variables)) {
    return kExitOk;
  }
  CheckModelSource(variables);
  const ModelFormat format = ParseTargetFormat(to, output);
  const bool gamma_given = GivenOnCommandLine(variables, "gamma");
  if (gamma_given && !(gamma >= 0.0 && gamma <= 1.0)) {
    throw InvalidInput("--gamma must be in [0, 1], got " +
                       internal::FormatNumber(gamma));
  }
  if (gamma_given && !FormatKeepsDiscount(format)) {
    throw InvalidInput(
        std::string("--gamma applies only with --to json, cassandra, bmdp or "
                    "petsc; the ") +
        FormatName(format) + " format has no discount");
  }
  OutputFiles outputs;
  if (format == ModelFormat::kPetsc) {
    // Three files, all or none: the sidecar that --mdp reads, and the two
    // PETSc files beside it.
    const PetscPaths paths = PetscPathsOf(output);
    outputs.Add("--output", paths.sidecar);
    outputs.Add("--output's matrix", paths.matrix);
    outputs.Add("--output's rewards", paths.rewards);
  } else {
    outputs.Add("--output", output);
  }
  const LoadedModel model = LoadModel(source);
  const std::optional<double> discount =
      gamma_given ? std::optional<double>(gamma) : model.discount;
  std::vector<std::string> warnings;
  switch (format) {
    case ModelFormat::kCassandra: {
      if (!discount) {
        throw InvalidInput(model.name +
                           " declares no discount, which a Cassandra file "
                           "needs: give --gamma");
      }
      outputs.Set("--output", WriteCassandra(model.mdp, *discount, &warnings));
      break;
    }
    case ModelFormat::kCsv:
      outputs.Set("--output", WriteMdpCsv(model.mdp, &warnings));
      break;
    case ModelFormat::kJson:
      outputs.Set("--output", WriteMdpJson(model.mdp, discount));
      break;
    case ModelFormat::kBinary:
      outputs.SetWriter("--output", [&](const ByteSink& sink) {
        WriteBinaryMdp(model.mdp, discount, sink);
      });
      break;
    case ModelFormat::kPetsc: {
      const PetscPaths paths = PetscPathsOf(output);
      outputs.Set("--output", WritePetscSidecar(model.mdp, discount, paths));
      outputs.SetWriter("--output's matrix", [&](const ByteSink& sink) {
        WritePetscMatrix(model.mdp, sink);
      });
      outputs.SetWriter("--output's rewards", [&](const ByteSink& sink) {
        WritePetscRewards(model.mdp, sink);
      });
      if (!RowsPayOneReward(model.mdp)) {
        warnings.push_back(
            model.name +
            " pays rewards that depend on the next state, which the PETSc "
            "files keep as their expectation r(s,a) (the same values and "
            "policies)");
      }
      break;
    }
  }
  if (model.discount && !FormatKeepsDiscount(format)) {
    warnings.push_back(internal::StrFormat(
        "the discount %s of %s is not written: the %s format has none (give "
        "--gamma %s to the commands that read it)",
        internal::FormatNumber(*model.discount).c_str(), model.name.c_str(),
        FormatName(format), internal::FormatNumber(*model.discount).c_str()));
  }
  if (model.mdp.num_shown_states() < model.mdp.num_states()) {
    warnings.push_back(internal::StrFormat(
        "%s adds %d terminal state(s) of its own after its %d, which the %s "
        "file lists as ordinary states",
        model.name.c_str(),
        model.mdp.num_states() - model.mdp.num_shown_states(),
        model.mdp.num_shown_states(), FormatName(format)));
  }
  for (const std::string& warning : warnings) {
    std::cerr << "bellman: warning: " << warning << "\n";
  }
  outputs.Write();
  return kExitOk;
}

}  // namespace bellman
