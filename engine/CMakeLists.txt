# The engines beside the in-memory one. petsc/: the model's rows spread over MPI
# processes, solved with PETSc's distributed matrices and Krylov solvers.
if(BELLMAN_WITH_PETSC)
  add_subdirectory(petsc)
endif()
