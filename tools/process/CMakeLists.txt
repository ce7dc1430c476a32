# bellman::process: the plumbing of a command's process: outputs written whole or
# not at all (atomic_file.h), signals held back while they are, and progress lines.
bellman_module(process DEPS bellman::base TEST_DEPS bellman::testing bellman::algorithms)
