# Three targets, so a program links only what it runs: planning and evaluation need
# Eigen alone; the LP-based algorithms add an LP backend; learning adds Ceres.
add_subdirectory(planning)
add_subdirectory(lp)
add_subdirectory(learning)

# bellman::algorithms: every algorithm.
add_library(bellman_algorithms INTERFACE)
add_library(bellman::algorithms ALIAS bellman_algorithms)
target_link_libraries(bellman_algorithms
                      INTERFACE bellman::planning bellman::lp bellman::learning)
bellman_package_target(bellman_algorithms algorithms
                       USES bellman::planning bellman::lp bellman::learning)
