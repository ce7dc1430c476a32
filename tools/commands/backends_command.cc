#include "bellman/backends/lp_registry.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/commands/lp_commands.h"
#include "bellman/tools/process/atomic_file.h"

namespace bellman {
namespace po = boost::program_options;
namespace {

std::string DefaultBackend() {
  const std::vector<std::string> backends = AvailableLpBackends();
  return backends.empty() ? std::string() : backends.front();
}

}  // namespace

po::options_description LpDescription(LpCommandOptions& options) {
  options.backend = DefaultBackend();
  po::options_description lp = OptionGroup("Linear programming");
  lp.add_options()("lp-backend",
                   po::value(&options.backend)->default_value(options.backend),
                   ("the LP solver, one of the backends compiled in: " +
                    AvailableLpBackendList() + " (see `bellman backends`)")
                       .c_str())(
      "lp-method", po::value(&options.method)->default_value(options.method),
      ("one of: " + internal::JoinNames(kLpMethods.Names()) +
       "; automatic lets the backend choose")
          .c_str())("lp-iteration-limit",
                    IntegerValue<int>(nullptr, 0)
                        ->value_name("N")
                        ->notifier([&options](int limit) {
                          options.iteration_limit = limit;
                        }),
                    "stop the LP after N simplex iterations (default: none)")(
      "lp-time-limit",
      po::value<double>()->value_name("SECONDS")->notifier(
          [&options](double limit) { options.time_limit = limit; }),
      "stop the LP after this long (default: none)");
  return lp;
}

std::unique_ptr<LpSolver> CreateSolver(const LpCommandOptions& options) {
  return CreateLpSolver(options.backend);
}

LpOptions ToLpOptions(const LpCommandOptions& options) {
  LpOptions lp;
  lp.method = ParseLpMethod(options.method);
  if (options.iteration_limit) lp.iteration_limit = *options.iteration_limit;
  if (options.time_limit) {
    if (!(*options.time_limit >= 0.0)) {
      throw InvalidInput("--lp-time-limit must be >= 0, got " +
                         internal::FormatNumber(*options.time_limit));
    }
    lp.time_limit_seconds = *options.time_limit;
  }
  return lp;
}

nlohmann::json LpJson(const std::string& backend, const LpResult& result,
                      bool timings) {
  nlohmann::json json = {
      {"lp_backend", backend},
      {"lp_status", LpStatusName(result.status)},
      {"lp_call_status", LpCallStatusName(result.call_status)},
      {"lp_message", result.message},
      {"lp_iterations", result.iterations}};
  if (timings) json["lp_seconds"] = result.seconds;
  return json;
}

int RunBackends(const std::vector<std::string>& args) {
  OutputOptions output;
  po::options_description options = OptionGroup("");
  options.add(ListingOutputDescription(output));
  po::variables_map variables;
  if (!ParseSubcommand(args, options, "Usage: bellman backends [options]",
                       "Lists the LP backends compiled in, which --lp-backend "
                       "accepts; the first is the default.",
                       variables)) {
    return kExitOk;
  }
  CheckOutputFormat(output);
  const std::vector<std::string> backends = AvailableLpBackends();
  std::string text;
  if (output.format == "json") {
    text = nlohmann::json({{"backends", backends},
                           {"default", DefaultBackend()},
                           {"methods", kLpMethods.Names()}})
               .dump(2) +
           "\n";
  } else if (backends.empty()) {
    text =
        "(no LP backend compiled in: configure with one of the "
        "BELLMAN_WITH_<backend> options ON)\n";
  } else {
    for (const std::string& name : backends) {
      text += name + (name == backends.front() ? "  (default)\n" : "\n");
    }
  }
  WriteOutput("--output", output.output, text);
  return kExitOk;
}

}  // namespace bellman
