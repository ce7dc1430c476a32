#include "bellman/tools/cli/plot_option.h"

#include "bellman/mdp/base/error.h"
#include "bellman/tools/drawing/picture.h"

namespace bellman {

void AddPlotOption(boost::program_options::options_description& group,
                   std::string& plot, const std::string& drawn) {
  group.add_options()(
      "plot", boost::program_options::value(&plot)->value_name("FILE"),
      ("also write FILE, a picture (.png or .svg) of " + drawn).c_str());
}

void CheckPlotFile(const std::string& plot) {
  if (!plot.empty()) PictureFormatOfPath(plot);
}

void CheckGridPlot(const std::string& plot, const LoadedModel& model) {
  if (!plot.empty() && !model.mdp.grid()) {
    throw InvalidInput("--plot draws grid pictures, and " + model.name +
                       " has no grid; --format json gives every value");
  }
}

}  // namespace bellman
