# bellman::cli: what several commands read from their command line: option groups
# and values, the model (--world, --map, --mdp, --gym, --random-size), a policy
# file, --plot and the JSON fields they share.
bellman_module(cli
  DEPS bellman::mdp bellman::worlds bellman::algorithms bellman::process
       bellman::drawing Boost::program_options nlohmann_json::nlohmann_json
  TEST_DEPS bellman::testing)
