#ifndef BELLMAN_TOOLS_COMMAND_LINE_H_
#define BELLMAN_TOOLS_COMMAND_LINE_H_

#include <boost/program_options.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace bellman {

// Exit codes of every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;  // bad input, unreadable file, failure
inline constexpr int kExitUsage = 2;  // unknown option, bad option value
inline constexpr int kExitNotConverged = 3;  // ran, but hit the iteration limit

// A group of options for --help, laid out for 100-column terminals (Boost's
// default of 80 splits long allowed-value lists mid-word).
boost::program_options::options_description OptionGroup(
    const std::string& caption);

// The value of a seed option (`--seed`, `--map-seed`) written into *seed: an
// integer from 0 to 2^64 - 1. Boost alone would read -1 as 2^64 - 1; this
// throws InvalidInput naming `option` instead.
boost::program_options::typed_value<std::string>* SeedValue(
    uint64_t* seed, const std::string& option);

// Where and how a command writes its result.
struct OutputOptions {
  std::string format = "text";
  std::string output;  // empty: standard output
  // Wall-clock fields in JSON (seconds, build_seconds, ...). Off by default so
  // that the same command with the same seed writes the same bytes.
  bool timings = false;
};
boost::program_options::options_description OutputDescription(
    OutputOptions& options);
// --format and --output alone, for the commands that list what is compiled in
// and time nothing.
boost::program_options::options_description ListingOutputDescription(
    OutputOptions& options);
// Throws InvalidInput unless format is "text" or "json".
void CheckOutputFormat(const OutputOptions& options);

// A subcommand's parsed command line: false when --help was asked for (and
// printed). `usage` is the first line of the help; `about` a paragraph under
// it.
bool ParseSubcommand(const std::vector<std::string>& args,
                     const boost::program_options::options_description& options,
                     const std::string& usage, const std::string& about,
                     boost::program_options::variables_map& variables);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_COMMAND_LINE_H_
