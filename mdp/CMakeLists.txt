add_subdirectory(base)
bellman_module(mdp PACKAGE DEPS bellman::base TEST_DEPS bellman::testing)
