# bellman::drawing: pictures of models and results (cairo PNG and SVG) and the text
# grids and tables the commands print.
bellman_module(drawing DEPS bellman::mdp bellman::algorithms bellman::process
               PRIVATE_DEPS PkgConfig::Cairo
               TEST_DEPS bellman::testing PkgConfig::Cairo pugixml::pugixml)
