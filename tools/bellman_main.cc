#include <boost/program_options/errors.hpp>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "mdp/error.h"
#include "mdp/strings.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/lp_commands.h"

namespace {

struct Subcommand {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>&);
};

const Subcommand kSubcommands[] = {
    {"solve", "plan on an MDP: value iteration, policy iteration and variants",
     bellman::RunSolve},
    {"irl",
     "inverse RL: a reward under which a policy is optimal (Ng & Russell)",
     bellman::RunIrl},
    {"backends", "list the LP backends compiled in", bellman::RunBackends},
    {"worlds", "list the built-in worlds", bellman::RunWorlds},
    {"map", "write a lake map (built-in, random or from a file) as text",
     bellman::RunMap},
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
  out << "\n`bellman COMMAND --help` lists a command's options and their "
         "defaults.\n"
         "Exit codes: 0 success, 1 bad input or failure, 2 bad command line,\n"
         "3 the iteration limit stopped an algorithm before convergence.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(std::cerr);
    return bellman::kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(std::cout);
    return bellman::kExitOk;
  }
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const Subcommand& command : kSubcommands) {
    if (name != command.name) continue;
    try {
      return command.run(args);
    } catch (const boost::program_options::error& e) {
      std::cerr << "bellman " << name << ": error: " << e.what()
                << " (see `bellman " << name << " --help`)\n";
      return bellman::kExitUsage;
    } catch (const bellman::InvalidInput& e) {
      std::cerr << "bellman " << name << ": error: " << e.what() << "\n";
      return bellman::kExitError;
    } catch (const std::bad_alloc&) {
      std::cerr << "bellman " << name << ": error: out of memory\n";
      return bellman::kExitError;
    } catch (const std::exception& e) {
      std::cerr << "bellman " << name << ": error: " << e.what() << "\n";
      return bellman::kExitError;
    }
  }
  std::vector<std::string> names;
  for (const Subcommand& command : kSubcommands) names.push_back(command.name);
  std::cerr << "bellman: error: unknown command '" << name
            << "'; available: " << bellman::JoinNames(names) << "\n";
  return bellman::kExitUsage;
}
