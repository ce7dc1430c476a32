#ifndef BELLMAN_TOOLS_COMMANDS_COMMANDS_H_
#define BELLMAN_TOOLS_COMMANDS_COMMANDS_H_

#include <exception>
#include <string>
#include <vector>

namespace bellman {

// The subcommands of `bellman`. Each takes its arguments (without the program
// and subcommand names), writes its result, and returns an exit code
// (command_line.h). Bad input is thrown as InvalidInput or a
// Boost.Program_options error; main turns it into one line on stderr.
int RunSolve(const std::vector<std::string>& args);
int RunWorlds(const std::vector<std::string>& args);
int RunMap(const std::vector<std::string>& args);
int RunPg(const std::vector<std::string>& args);
int RunEvaluate(const std::vector<std::string>& args);
int RunReport(const std::vector<std::string>& args);
int RunSimulate(const std::vector<std::string>& args);
int RunLearn(const std::vector<std::string>& args);
int RunConvert(const std::vector<std::string>& args);

// Thrown on every rank of a distributed run (solve --engine petsc) once rank
// 0 has printed the error, as the shell would have: the shell exits with
// kExitError and prints nothing, so that the message appears once.
struct ErrorReportedByRankZero : std::exception {
  const char* what() const noexcept override { return "reported by rank 0"; }
};
// In tools/commands/lp_commands.h, with the LP options they share: RunIrl,
// RunBackends.

}  // namespace bellman

#endif  // BELLMAN_TOOLS_COMMANDS_COMMANDS_H_
