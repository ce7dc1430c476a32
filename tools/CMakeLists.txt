bellman_module(tools
  DEPS bellman::mdp bellman::worlds bellman::algorithms Boost::program_options
       nlohmann_json::nlohmann_json
  EXCLUDE bellman_main.cc
  TEST_DEPS bellman::testing)
add_executable(bellman bellman_main.cc)
target_link_libraries(bellman PRIVATE bellman::tools)
