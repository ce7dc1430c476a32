# Three targets, so a program links only what it runs: planning and evaluation need
# Eigen alone; the LP-based algorithms add an LP backend; learning adds Ceres.
add_subdirectory(planning)
add_subdirectory(lp)
add_subdirectory(learning)

# bellman::algorithms: every algorithm.
bellman_module(algorithms DEPS bellman::planning bellman::lp bellman::learning
               TEST_DEPS bellman::testing bellman::worlds)
