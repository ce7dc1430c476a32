# bellman::commands: one file per subcommand of `bellman`, each a function from its
# arguments to an exit code (commands.h).
bellman_module(commands DEPS bellman::cli bellman::backends bellman::report)
if(BELLMAN_WITH_PETSC)
  # solve --engine petsc (distributed_solve.cc).
  target_link_libraries(bellman_commands PRIVATE bellman::petsc)
  target_compile_definitions(bellman_commands PRIVATE BELLMAN_WITH_PETSC)
endif()
