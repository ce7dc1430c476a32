#ifndef BELLMAN_TOOLS_COMMANDS_LP_COMMANDS_H_
#define BELLMAN_TOOLS_COMMANDS_LP_COMMANDS_H_

#include <boost/program_options.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bellman/backends/lp_solver.h"

namespace bellman {

// `bellman irl`: Ng & Russell's LP inverse RL on a world and an expert policy
// (docs/irl.md).
int RunIrl(const std::vector<std::string>& args);
// `bellman backends`: the LP backends compiled in.
int RunBackends(const std::vector<std::string>& args);

// The LP options of every command that solves an LP, as given on the command
// line: --lp-backend, --lp-method, --lp-iteration-limit, --lp-time-limit.
struct LpCommandOptions {
  std::string backend;  // the first of AvailableLpBackends() unless given
  std::string method = "automatic";
  // Unset: no limit. No value of the option itself means "none", so that
  // --lp-time-limit -1 is an error rather than a silent "no limit".
  std::optional<int> iteration_limit;
  std::optional<double> time_limit;  // seconds
};

// The group of those options, its help listing the backends compiled in.
boost::program_options::options_description LpDescription(
    LpCommandOptions& options);

// The backend named by --lp-backend. Throws InvalidInput listing the
// available ones for an unknown name.
std::unique_ptr<LpSolver> CreateSolver(const LpCommandOptions& options);

// LpOptions from the command line. Throws InvalidInput for an unknown method
// (listing the valid ones) or a negative time limit (the iteration limit's
// option takes integers from 0 only).
LpOptions ToLpOptions(const LpCommandOptions& options);

// The fields that describe an LP run in a command's JSON: lp_backend,
// lp_status, lp_call_status, lp_message, lp_iterations, and lp_seconds only
// when `timings` (--timings: wall-clock fields would make the same run's JSON
// differ).
nlohmann::json LpJson(const std::string& backend, const LpResult& result,
                      bool timings);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_COMMANDS_LP_COMMANDS_H_
