# Pictures are drawn with cairo; their tests read SVG back with pugixml.
find_package(PkgConfig REQUIRED)
pkg_check_modules(Cairo REQUIRED IMPORTED_TARGET cairo)
# report.md becomes report.html through GitHub's CommonMark (with tables).
pkg_check_modules(CmarkGfm REQUIRED IMPORTED_TARGET libcmark-gfm)
if(BELLMAN_BUILD_TESTS)
  find_package(pugixml REQUIRED)
endif()

bellman_module(tools
  DEPS bellman::mdp bellman::worlds bellman::algorithms Boost::program_options
       nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::Cairo PkgConfig::CmarkGfm
  EXCLUDE bellman_main.cc
  TEST_DEPS bellman::testing PkgConfig::Cairo pugixml::pugixml)
add_executable(bellman bellman_main.cc)
target_link_libraries(bellman PRIVATE bellman::tools)
# `bellman --version` prints the project's version, set once in project().
set_property(SOURCE subcommands.cc APPEND PROPERTY COMPILE_DEFINITIONS
             BELLMAN_VERSION="${PROJECT_VERSION}")
