#ifndef BELLMAN_TOOLS_SUBCOMMANDS_H_
#define BELLMAN_TOOLS_SUBCOMMANDS_H_

#include <span>
#include <string>
#include <vector>

namespace bellman {

// One `bellman` subcommand: its name, a line for the usage text, and the
// function that runs it (commands.h).
struct Subcommand {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>&);
};

// Every subcommand, in the order the usage text lists them.
std::span<const Subcommand> Subcommands();

// The whole `bellman` command line after the program name: picks the
// subcommand, runs it, and turns every error into one line on stderr and an
// exit code (command_line.h). Never throws.
int RunBellman(const std::vector<std::string>& args);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_SUBCOMMANDS_H_
