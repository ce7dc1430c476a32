add_library(bellman_testing random_mdp.cc test_models.cc)
add_library(bellman::testing ALIAS bellman_testing)
target_include_directories(bellman_testing PUBLIC ${BELLMAN_INCLUDE_DIR})
target_link_libraries(bellman_testing PUBLIC bellman::mdp bellman::worlds GTest::gtest)

# End-to-end tests of the bellman command, one file per subcommand or theme
# (cli*_test.cc), sharing the fixture in cli_fixture.h.
# Their pictures are read back as SVG with pugixml.
find_package(pugixml REQUIRED)
file(GLOB cli_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli*_test.cc)
bellman_test(command_tests SOURCES ${cli_test_sources}
             LIBS bellman::algorithms bellman::worlds nlohmann_json::nlohmann_json
                  pugixml::pugixml)
target_compile_definitions(command_tests PRIVATE BELLMAN_BINARY="$<TARGET_FILE:bellman>")
add_dependencies(command_tests bellman)
