# bellman::backends: the LP layer (LpProblem, LpSolver, the registry) and one adapter
# per solver. An adapter whose option is ON links its solver and defines
# BELLMAN_HAVE_<NAME>, which the registry reads; one whose option is OFF is left out.

# bellman_lp_backend(NAME OPTION TARGET DEBIAN_PACKAGE): finds package NAME (through
# cmake/Find<NAME>.cmake) when OPTION is ON, and fails with the package to install
# when it is missing.
macro(bellman_lp_backend name option target debian_package)
  if(${option})
    find_package(${name})
    if(NOT ${name}_FOUND)
      message(FATAL_ERROR
        "${option} is ON but ${name} was not found: install the Debian package "
        "${debian_package} (apt-get install ${debian_package}), or configure with "
        "-D${option}=OFF.")
    endif()
    list(APPEND backend_targets ${target})
    list(APPEND backend_packages ${name})
    list(APPEND backend_definitions BELLMAN_HAVE_${name})
  else()
    string(TOLOWER ${name} lower_name)
    list(APPEND disabled_sources ${lower_name}_solver.cc)
  endif()
endmacro()

set(backend_targets)
set(backend_packages)
set(backend_definitions)
set(disabled_sources)
bellman_lp_backend(GLPK BELLMAN_WITH_GLPK GLPK::GLPK libglpk-dev)
bellman_lp_backend(CLP BELLMAN_WITH_CLP CLP::CLP coinor-libclp-dev)

bellman_module(backends PACKAGE DEPS bellman::base PRIVATE_DEPS ${backend_targets}
               FINDS ${backend_packages}
               EXCLUDE ${disabled_sources})
target_compile_definitions(bellman_backends PUBLIC ${backend_definitions})
