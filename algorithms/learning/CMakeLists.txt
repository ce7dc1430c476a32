# bellman::learning: TD policy evaluation with function approximation (the fitted
# regressions through Ceres) and policy gradient.
bellman_module(learning DEPS bellman::planning PRIVATE_DEPS Eigen3::Eigen Ceres::ceres
               TEST_DEPS bellman::testing bellman::worlds Eigen3::Eigen)
