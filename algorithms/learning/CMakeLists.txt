# bellman::learning: TD policy evaluation with function approximation (the fitted
# regressions through Ceres) and policy gradient.
bellman_module(learning PACKAGE DEPS bellman::planning
               PRIVATE_DEPS $<BUILD_INTERFACE:Eigen3::Eigen> Ceres::ceres FINDS Ceres
               TEST_DEPS bellman::testing bellman::worlds Eigen3::Eigen)
