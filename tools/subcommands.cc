#include "bellman/tools/subcommands.h"

#include <boost/program_options/errors.hpp>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/cli/command_line.h"
#include "bellman/tools/commands/commands.h"
#include "bellman/tools/commands/lp_commands.h"

namespace bellman {
namespace {

const Subcommand kSubcommands[] = {
    {"solve", "plan on an MDP: value iteration, policy iteration and variants",
     RunSolve},
    {"irl",
     "inverse RL: a reward under which a policy is optimal (Ng & Russell)",
     RunIrl},
    {"pg", "policy gradient: train a softmax policy, or --check estimators",
     RunPg},
    {"evaluate", "policy evaluation by TD, fitted TD or LSTD", RunEvaluate},
    {"simulate", "Monte-Carlo episodes of a policy against its exact value",
     RunSimulate},
    {"learn", "model-free control: Q-learning, SARSA, expected SARSA",
     RunLearn},
    {"report", "the course study of a world: a folder with report.html",
     RunReport},
    {"convert", "write a model as JSON, Cassandra (.mdp) or CSV", RunConvert},
    {"backends", "list the LP backends compiled in", RunBackends},
    {"worlds", "list the built-in worlds", RunWorlds},
    {"map", "write a lake map (built-in, random or from a file) as text",
     RunMap},
};

void PrintUsage(std::ostream& out) {
  out << "Usage: bellman COMMAND [options]\n\n"
         "Bellman solves, learns and inverts finite Markov decision "
         "processes.\n\n"
         "Commands:\n";
  for (const Subcommand& command : kSubcommands) {
    out << "  " << command.name
        << std::string(10 - std::string(command.name).size(), ' ')
        << command.summary << "\n";
  }
  out << "\n`bellman COMMAND --help` (or `bellman help COMMAND`) lists a "
         "command's options\nand their defaults; `bellman --version` prints "
         "the version.\n"
         "Exit codes: 0 success, 1 bad input or failure, 2 bad command line,\n"
         "3 the iteration limit stopped an algorithm before convergence.\n";
}

const Subcommand* FindSubcommand(const std::string& name) {
  for (const Subcommand& command : kSubcommands) {
    if (name == command.name) return &command;
  }
  return nullptr;
}

int UnknownCommand(const std::string& name) {
  std::vector<std::string> names;
  for (const Subcommand& command : kSubcommands) names.push_back(command.name);
  std::cerr << "bellman: error: unknown command '" << name
            << "'; available: " << internal::JoinNames(names) << "\n";
  return kExitUsage;
}

}  // namespace

std::span<const Subcommand> Subcommands() { return kSubcommands; }

int RunBellman(const std::vector<std::string>& args) {
  if (args.empty()) {
    PrintUsage(std::cerr);
    return kExitUsage;
  }
  const std::string& name = args.front();
  if (name == "--version" || name == "-V") {
    if (args.size() > 1) {
      std::cerr << "bellman: error: " << name << " takes no arguments\n";
      return kExitUsage;
    }
    std::cout << "bellman " << BELLMAN_VERSION << "\n";
    return kExitOk;
  }
  const auto asks_for_help = [](const std::string& word) {
    return word == "--help" || word == "-h" || word == "help";
  };
  if (asks_for_help(name)) {
    // `bellman help --help` asks about help itself: the usage says it.
    if (args.size() == 1 || (args.size() == 2 && asks_for_help(args[1]))) {
      PrintUsage(std::cout);
      return kExitOk;
    }
    if (args.size() > 2) {
      std::cerr << "bellman: error: " << name
                << " takes one command, as in `bellman help solve`\n";
      return kExitUsage;
    }
    // `bellman help CMD` is `bellman CMD --help`.
    if (FindSubcommand(args[1]) != nullptr) {
      return RunBellman({args[1], "--help"});
    }
    return UnknownCommand(args[1]);
  }
  const Subcommand* command = FindSubcommand(name);
  if (command == nullptr) return UnknownCommand(name);
  const std::vector<std::string> command_args(args.begin() + 1, args.end());
  try {
    return command->run(command_args);
  } catch (const ErrorReportedByRankZero&) {
    return kExitError;
  } catch (const boost::program_options::error& e) {
    std::cerr << "bellman " << name << ": error: " << e.what()
              << " (see `bellman " << name << " --help`)\n";
    return kExitUsage;
  } catch (const InvalidInput& e) {
    std::cerr << "bellman " << name << ": error: " << e.what() << "\n";
    return kExitError;
  } catch (const std::bad_alloc&) {
    std::cerr << "bellman " << name << ": error: out of memory\n";
    return kExitError;
  } catch (const std::exception& e) {
    std::cerr << "bellman " << name << ": error: " << e.what() << "\n";
    return kExitError;
  }
}

}  // namespace bellman
