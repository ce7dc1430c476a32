#include "bellman/worlds/model_sources.h"

#include <unistd.h>

#include <iterator>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/worlds/lake_sources.h"
#include "bellman/worlds/mdp_json.h"
#include "bellman/worlds/world_registry.h"

namespace bellman {
namespace {

std::string FormatBytes(double bytes) {
  const char* const units[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  int unit = 0;
  while (bytes >= 1000.0 && unit + 1 < static_cast<int>(std::size(units))) {
    bytes /= 1000.0;
    ++unit;
  }
  return internal::StrFormat("%.3g %s", bytes, units[unit]);
}

// Appends those of `more` whose name `options` lacks.
void AddNew(std::vector<Parameter>& options,
            const std::vector<Parameter>& more) {
  for (const Parameter& parameter : more) {
    bool known = false;
    for (const Parameter& option : options)
      known |= option.name == parameter.name;
    if (!known) options.push_back(parameter);
  }
}

// --world NAME: a built-in world with its own options.
ModelSource WorldSource() {
  ModelSource source;
  source.choice = {
      .name = "world",
      .value = std::string("frozenlake8x8"),
      .help = "a built-in world: " + internal::JoinNames(BuiltinWorldNames()) +
              " (see `bellman worlds`)"};
  source.kind = SourceKind::kWorld;
  source.build = [](const ParameterValues& values) -> ModelFile {
    const World& world = FindWorld(values.Text("world"));
    ParameterValues own;
    for (const Parameter& parameter : world.parameters) {
      own.Set(parameter.name, values.Value(parameter.name));
    }
    return world.Build(own);
  };
  source.lake_map = [](const ParameterValues& values) {
    const World& world = FindWorld(values.Text("world"));
    if (!world.lake_map) {
      throw InvalidInput("world '" + world.name +
                         "' is not a lake and has no map");
    }
    return world.lake_map();
  };
  source.model_name = [](const ParameterValues& values) {
    return values.Text("world");
  };
  return source;
}

}  // namespace

std::vector<Parameter> ModelSource::Options(
    const ParameterValues& values) const {
  std::vector<Parameter> options = parameters;
  switch (kind) {
    case SourceKind::kWorld:
      AddNew(options, FindWorld(values.Text(choice.name)).parameters);
      break;
    case SourceKind::kLake:
      AddNew(options, LakeDynamicsParameters());
      break;
    case SourceKind::kFile:
      AddNew(options, FileParameters());
      break;
  }
  return options;
}

std::vector<Parameter> ModelSource::AllOptions() const {
  if (kind != SourceKind::kWorld) return Options({});
  std::vector<Parameter> options = parameters;
  for (const World& world : BuiltinWorlds()) AddNew(options, world.parameters);
  return options;
}

const std::vector<ModelSource>& ModelSources() {
  static const std::vector<ModelSource> sources = {
      WorldSource(),
      LakeMapFileSource(),
      RandomLakeSource(),
      FileFormat("mdp", "FILE",
                 "any finite MDP, by the file's extension (any case): .mdp or "
                 ".pomdp the Cassandra text format, .csv rows s,a,s',p,r, "
                 ".bmdp Bellman's binary format, .petsc the sidecar of PETSc "
                 "binary files, else Bellman's JSON (README: 'Worlds and "
                 "files')",
                 ReadModelFile),
      FileFormat("gym", "FILE.json",
                 "a Gymnasium P table dumped to JSON: {\"s\": {\"a\": [[p, "
                 "s', r, done], ...]}}",
                 ReadGymJson),
  };
  return sources;
}

const ModelSource& ChosenSource(const ParameterValues& values) {
  for (const ModelSource& source : ModelSources()) {
    if (source.choice.has_default || !values.Has(source.choice.name)) continue;
    const ParameterValue& value = values.Value(source.choice.name);
    const std::string* text = std::get_if<std::string>(&value);
    const int* count = std::get_if<int>(&value);
    if ((text && !text->empty()) || (count && *count != 0)) return source;
  }
  return ModelSources().front();
}

const std::vector<Parameter>& FileParameters() {
  static const std::vector<Parameter> parameters = {
      {.name = "row-sum-tolerance",
       .value = 1e-9,
       .help = "model files: accepted |sum of a row - 1|"}};
  return parameters;
}

ModelSource FileFormat(std::string option, std::string value_name,
                       std::string help, FileReader read) {
  ModelSource source;
  source.choice = {.name = option,
                   .value = std::string(),
                   .help = std::move(help),
                   .value_name = std::move(value_name),
                   .has_default = false};
  source.kind = SourceKind::kFile;
  source.reads_file = true;
  source.build = [option, read](const ParameterValues& values) {
    // The sums are checked against --row-sum-tolerance, which the message
    // then names: the readers know no options.
    try {
      return read(values.Text(option), values.Real("row-sum-tolerance"));
    } catch (const ProbabilitySumError& error) {
      throw InvalidInput(std::string(error.what()) +
                         "; --row-sum-tolerance sets the tolerance");
    }
  };
  source.model_name = [option](const ParameterValues& values) {
    return values.Text(option);
  };
  return source;
}

std::string JoinWith(const std::vector<std::string>& words,
                     const std::string& last_joint) {
  std::string joined;
  for (size_t k = 0; k < words.size(); ++k) {
    if (k > 0) joined += k + 1 == words.size() ? " " + last_joint + " " : ", ";
    joined += words[k];
  }
  return joined;
}

void CheckFitsInMemory(double bytes, const std::string& what,
                       const std::string& model) {
  const double physical = static_cast<double>(sysconf(_SC_PHYS_PAGES)) *
                          static_cast<double>(sysconf(_SC_PAGESIZE));
  if (physical > 0.0 && bytes > physical) {
    throw InvalidInput(internal::StrFormat(
        "%s: %s needs about %s of memory to build and solve, more than this "
        "machine has (%s)",
        what.c_str(), model.c_str(), FormatBytes(bytes).c_str(),
        FormatBytes(physical).c_str()));
  }
}

}  // namespace bellman
