# bellman::lp: what is solved as a linear program through an LP backend: planning
# by the primal LP, and inverse RL (Ng & Russell).
bellman_module(lp PACKAGE DEPS bellman::planning bellman::backends
               PRIVATE_DEPS $<BUILD_INTERFACE:Eigen3::Eigen>
               TEST_DEPS bellman::testing bellman::worlds Eigen3::Eigen)
