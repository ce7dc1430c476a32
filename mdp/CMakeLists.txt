bellman_module(mdp TEST_DEPS bellman::testing)
