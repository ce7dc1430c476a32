# The Python package `bellman`: the compiled extension bellman._bellman (the C++
# API through pybind11) under the pure-Python package in bellman/.
#
# The build tree holds an importable copy in ${CMAKE_CURRENT_BINARY_DIR}
# (PYTHONPATH=build/python); `cmake --install` puts the package in
# ${BELLMAN_PYTHON_INSTALL_DIR} below the prefix.
find_package(Python 3.9 COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python_NumPy_FOUND)
  message(FATAL_ERROR
    "The Python module needs python3-dev and python3-numpy for ${Python_EXECUTABLE} "
    "(scripts/setup.sh installs Debian's; choose the interpreter with "
    "-DPython_EXECUTABLE=/usr/bin/python3), or configure with -DBELLMAN_PYTHON=OFF.")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "The Python module needs pybind11 (Debian's pybind11-dev, "
                      "scripts/setup.sh), or configure with -DBELLMAN_PYTHON=OFF.")
endif()

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/bellman)
file(GLOB_RECURSE python_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/bellman/*.py)

# NO_EXTRAS: no link-time optimisation, which buys nothing here (the work is in
# the static libraries, built without it) and breaks the link of the
# instrumented builds (libFuzzer's coverage sections).
pybind11_add_module(bellman_python MODULE NO_EXTRAS
                    bindings/module.cc bindings/models.cc bindings/planning.cc
                    bindings/learning.cc bindings/toolbox.cc)
set_target_properties(bellman_python PROPERTIES
                      OUTPUT_NAME _bellman
                      LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(bellman_python PRIVATE bellman::algorithms bellman::worlds
                      bellman::backends bellman::report)

# The pure-Python files are copied beside the extension whenever they change, so
# that the build tree's package is complete.
set(copied)
foreach(source ${python_sources})
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${source}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${source}
                             ${CMAKE_CURRENT_BINARY_DIR}/${source}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  list(APPEND copied ${CMAKE_CURRENT_BINARY_DIR}/${source})
endforeach()
add_custom_target(bellman_python_sources ALL DEPENDS ${copied})
add_dependencies(bellman_python bellman_python_sources)

set(BELLMAN_PYTHON_INSTALL_DIR
    lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages
    CACHE STRING "Where `cmake --install` puts the Python package, below the prefix")
if(BELLMAN_INSTALL)
  install(TARGETS bellman_python LIBRARY DESTINATION ${BELLMAN_PYTHON_INSTALL_DIR}/bellman)
  install(DIRECTORY bellman DESTINATION ${BELLMAN_PYTHON_INSTALL_DIR}
          FILES_MATCHING PATTERN "*.py")
endif()

if(BELLMAN_BUILD_TESTS)
  set(python_test_environment "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
                              "PYTHONDONTWRITEBYTECODE=1")
  if(BELLMAN_SANITIZE OR BELLMAN_FUZZ)
    # The interpreter itself is not instrumented, so the sanitizers' runtime is
    # preloaded into it for the extension's checks; the interpreter's own
    # allocations alive at exit would read as leaks, so those are not checked.
    foreach(runtime libclang_rt.asan-${CMAKE_SYSTEM_PROCESSOR}.so libasan.so)
      execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${runtime}
                      OUTPUT_VARIABLE sanitizer_runtime
                      OUTPUT_STRIP_TRAILING_WHITESPACE)
      if(IS_ABSOLUTE "${sanitizer_runtime}" AND EXISTS "${sanitizer_runtime}")
        break()
      endif()
    endforeach()
    if(NOT EXISTS "${sanitizer_runtime}")
      message(FATAL_ERROR "no AddressSanitizer runtime found for the Python tests")
    endif()
    list(APPEND python_test_environment "LD_PRELOAD=${sanitizer_runtime}"
         "ASAN_OPTIONS=exitcode=86:detect_leaks=0")
  endif()
  add_test(NAME python_tests
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES ENVIRONMENT "${python_test_environment}")
  # The Python benchmark on a 16 x 16 lake, under a second: that it runs and its
  # two sweeps agree (it asserts so), not its figures.
  add_test(NAME python_bench_smoke
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/python/vi_sweep.py 16
                   --quick)
  set_tests_properties(python_bench_smoke PROPERTIES
                       ENVIRONMENT "${python_test_environment}")
endif()
