# bellman::base: what every layer uses and none of them is about: the one error
# type, string formatting, stopwatches, seeded random numbers and reading files.
bellman_module(base PACKAGE)
