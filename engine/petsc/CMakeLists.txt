# bellman::petsc: the distributed engine (`bellman solve --engine petsc`). Debian's
# petsc-dev names OpenMPI in neither its pkg-config file nor its CMake files, so MPI
# is found on its own.
# The C API from C++: without the deprecated C++ bindings.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
bellman_module(petsc
  DEPS bellman::planning bellman::worlds PkgConfig::PETSc MPI::MPI_CXX
  TEST_DEPS bellman::algorithms nlohmann_json::nlohmann_json)
if(TARGET petsc_tests)
  # The tests run the bellman command under mpirun (MPIEXEC_EXECUTABLE, found by
  # FindMPI beside the compiler wrappers).
  target_compile_definitions(petsc_tests PRIVATE BELLMAN_BINARY="$<TARGET_FILE:bellman>"
                             BELLMAN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(petsc_tests bellman)
endif()
if(BELLMAN_BUILD_TESTS)
  add_library(mpi_init_trap MODULE testing/mpi_init_trap.cc)
  add_dependencies(petsc_tests mpi_init_trap)
  target_compile_definitions(petsc_tests PRIVATE
                             BELLMAN_MPI_INIT_TRAP="$<TARGET_FILE:mpi_init_trap>")
endif()
