#ifndef BELLMAN_TOOLS_CLI_PLOT_OPTION_H_
#define BELLMAN_TOOLS_CLI_PLOT_OPTION_H_

#include <boost/program_options.hpp>
#include <string>

#include "bellman/tools/cli/model_source.h"

namespace bellman {

// Adds the --plot FILE option of the commands that draw what they computed to
// `group`: `drawn` ("the learning curve") says what the picture shows, for
// --help.
void AddPlotOption(boost::program_options::options_description& group,
                   std::string& plot, const std::string& drawn);

// Before any work: an unknown extension fails at once rather than after a long
// run. Nothing to check when no plot was asked for.
void CheckPlotFile(const std::string& plot);

// A grid picture needs a grid: throws InvalidInput, saying where the numbers
// are instead, when `model` has none and a plot was asked for.
void CheckGridPlot(const std::string& plot, const LoadedModel& model);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_CLI_PLOT_OPTION_H_
