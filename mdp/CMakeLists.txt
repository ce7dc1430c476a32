add_subdirectory(base)
bellman_module(mdp DEPS bellman::base TEST_DEPS bellman::testing)
