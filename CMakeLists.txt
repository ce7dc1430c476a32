cmake_minimum_required(VERSION 3.25)
project(Bellman VERSION 0.1.0 LANGUAGES CXX)

# Our targets require C++20 themselves (target_compile_features in
# cmake/BellmanHelpers.cmake), so these settings only fill in what the targets do
# not say, for this folder and below.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(BELLMAN_WITH_GLPK "Build the GLPK LP backend" ON)
option(BELLMAN_WITH_CLP "Build the COIN-OR CLP LP backend" ON)
# A project that adds Bellman with add_subdirectory or FetchContent builds its
# libraries and the bellman command, not our tests and benchmarks.
option(BELLMAN_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(BELLMAN_BUILD_BENCHMARKS "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(BELLMAN_INSTALL "Install the headers, libraries, bellman and the CMake package"
       ${PROJECT_IS_TOP_LEVEL})

# The Python module (python/): needs Debian's python3-dev, pybind11-dev and
# python3-numpy (scripts/setup.sh installs them).
option(BELLMAN_PYTHON "Build the Python module bellman (python/)" ${PROJECT_IS_TOP_LEVEL})

# The distributed engine (`solve --engine petsc`, engine/petsc/): on where PETSc
# is found (Debian's petsc-dev, with OpenMPI; scripts/setup.sh installs them).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSc QUIET IMPORTED_TARGET PETSc)
option(BELLMAN_WITH_PETSC "Build the PETSc/MPI engine (solve --engine petsc)" ${PETSc_FOUND})
if(BELLMAN_WITH_PETSC AND NOT PETSc_FOUND)
  message(FATAL_ERROR "BELLMAN_WITH_PETSC is on but pkg-config finds no PETSc (petsc-dev)")
elseif(NOT BELLMAN_WITH_PETSC)
  message(STATUS "Bellman: without the PETSc engine (no PETSc found, or BELLMAN_WITH_PETSC=OFF)")
endif()

option(BELLMAN_SANITIZE
       "Build with AddressSanitizer and UndefinedBehaviorSanitizer (tests in CI)" OFF)
option(BELLMAN_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)

# The build type, the warnings and the instrumented builds are ours to choose
# only when Bellman is the project being built; as a subproject it compiles with
# the flags of the project that includes it.
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  add_compile_options(-Wall -Wextra -Wpedantic)
  if(BELLMAN_SANITIZE)
    # -O1 keeps the suite fast enough for CI, and -g1 (line tables only) gives
    # reports their file:line at a fraction of -g's compile time; no recovery,
    # so the first report fails the test that triggered it.
    add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                        -fno-omit-frame-pointer -O1 -g1)
    add_link_options(-fsanitize=address,undefined)
  endif()
  if(BELLMAN_FUZZ)
    # Every library is instrumented for libFuzzer's coverage and checked by ASan
    # and UBSan; only the fuzz targets link libFuzzer's main (fuzz/).
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                        -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g1)
    add_link_options(-fsanitize=address,undefined)
  endif()
elseif(BELLMAN_SANITIZE OR BELLMAN_FUZZ)
  message(FATAL_ERROR "BELLMAN_SANITIZE and BELLMAN_FUZZ apply only when Bellman "
                      "is the top-level project; a parent project sets its own flags.")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(Ceres 2 REQUIRED)
# The sweep kernels' threads.
find_package(OpenMP REQUIRED COMPONENTS CXX)

if(BELLMAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

if(BELLMAN_PYTHON)
  # The libraries are linked into the extension module, a shared object.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

include(BellmanHelpers)

# Every source includes a header by the path it has once installed,
# "bellman/<folder>/<file>.h"; in the build tree that prefix is a link to the
# source folder, so the two spellings cannot drift apart.
set(BELLMAN_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${BELLMAN_INCLUDE_DIR})
file(CREATE_LINK ${PROJECT_SOURCE_DIR} ${BELLMAN_INCLUDE_DIR}/bellman SYMBOLIC)

add_subdirectory(mdp)
add_subdirectory(backends)
add_subdirectory(worlds)
add_subdirectory(algorithms)
add_subdirectory(engine)
add_subdirectory(tools)
if(BELLMAN_PYTHON)
  add_subdirectory(python)
endif()
include(BellmanPackage)
if(BELLMAN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(BELLMAN_FUZZ)
  add_subdirectory(fuzz)
endif()
if(BELLMAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
