bellman_module(algorithms DEPS bellman::mdp bellman::backends
               PRIVATE_DEPS Eigen3::Eigen Ceres::ceres
               TEST_DEPS bellman::testing bellman::worlds Eigen3::Eigen)
