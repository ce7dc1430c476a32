#include "tools/command_line.h"

#include <iostream>

#include "mdp/error.h"

namespace bellman {
namespace po = boost::program_options;
namespace {

constexpr unsigned kHelpLineLength = 100;

}  // namespace

po::options_description OptionGroup(const std::string& caption) {
  return po::options_description(caption, kHelpLineLength, kHelpLineLength / 2);
}

po::options_description OutputDescription(OutputOptions& options) {
  po::options_description output = OptionGroup("Output");
  output.add_options()(
      "format", po::value(&options.format)->default_value(options.format),
      "text (grids for people) or json (stable fields for scripts, see "
      "README)")("output,o", po::value(&options.output)->value_name("FILE"),
                 "write the result to FILE (complete or not at all) instead of "
                 "standard output")(
      "timings", po::bool_switch(&options.timings),
      "add wall-clock times to JSON output (off by default, so the same "
      "command and seed give byte-identical JSON)");
  return output;
}

void CheckOutputFormat(const OutputOptions& options) {
  if (options.format != "text" && options.format != "json") {
    throw InvalidInput("--format must be text or json, got '" + options.format +
                       "'");
  }
}

bool ParseSubcommand(const std::vector<std::string>& args,
                     const po::options_description& options,
                     const std::string& usage, const std::string& about,
                     po::variables_map& variables) {
  po::options_description all = OptionGroup("");
  all.add_options()("help,h", "show this help and exit");
  all.add(options);
  po::store(po::command_line_parser(args).options(all).run(), variables);
  if (variables.count("help")) {
    std::cout << usage << "\n\n" << about << "\n" << all << "\n";
    return false;
  }
  po::notify(variables);
  return true;
}

}  // namespace bellman
