# Pictures are drawn with cairo; their tests read SVG back with pugixml.
find_package(PkgConfig REQUIRED)
pkg_check_modules(Cairo REQUIRED IMPORTED_TARGET cairo)
# report.md becomes report.html through GitHub's CommonMark (with tables).
pkg_check_modules(CmarkGfm REQUIRED IMPORTED_TARGET libcmark-gfm)
if(BELLMAN_BUILD_TESTS)
  find_package(pugixml REQUIRED)
endif()

# The rooms, each its own target, in the order they depend on each other.
add_subdirectory(process)
add_subdirectory(drawing)
add_subdirectory(cli)
add_subdirectory(report)
add_subdirectory(commands)

# bellman::tools: the shell that finds a subcommand and turns what it throws into a
# one-line message and an exit code.
bellman_module(tools DEPS bellman::commands EXCLUDE bellman_main.cc)
add_executable(bellman bellman_main.cc)
target_link_libraries(bellman PRIVATE bellman::tools)
# `bellman --version` prints the project's version, set once in project().
set_property(SOURCE subcommands.cc APPEND PROPERTY COMPILE_DEFINITIONS
             BELLMAN_VERSION="${PROJECT_VERSION}")
if(BELLMAN_INSTALL)
  install(TARGETS bellman RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
