bellman_module(algorithms DEPS bellman::mdp PRIVATE_DEPS Eigen3::Eigen
               TEST_DEPS bellman::testing bellman::worlds)
