# bellman::commands: one file per subcommand of `bellman`, each a function from its
# arguments to an exit code (commands.h).
bellman_module(commands DEPS bellman::cli bellman::backends bellman::report)
