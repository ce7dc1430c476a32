# bellman_module(NAME DEPS... EXCLUDE files...): the library of one folder,
# bellman::NAME, from every .cc in the folder that is not a test, a benchmark or
# listed in EXCLUDE (a program's main, say); and, when tests are built, one
# GoogleTest executable NAME_tests from its *_test.cc files, registered with CTest.
# Sources are globbed with CONFIGURE_DEPENDS, so adding a file needs no CMake edit.
function(bellman_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS;TEST_DEPS;EXCLUDE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  file(GLOB benchmarks CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
  if(tests)
    list(REMOVE_ITEM sources ${tests})
  endif()
  if(benchmarks)
    list(REMOVE_ITEM sources ${benchmarks})
  endif()
  foreach(excluded ${ARG_EXCLUDE})
    list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/${excluded})
  endforeach()
  add_library(bellman_${name} ${sources})
  add_library(bellman::${name} ALIAS bellman_${name})
  target_include_directories(bellman_${name} PUBLIC $<BUILD_INTERFACE:${BELLMAN_INCLUDE_DIR}>)
  target_link_libraries(bellman_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  if(BELLMAN_BUILD_TESTS AND tests)
    bellman_test(${name}_tests SOURCES ${tests} LIBS bellman::${name} ${ARG_TEST_DEPS})
  endif()
endfunction()

# bellman_test(NAME SOURCES... LIBS...): one GoogleTest executable registered with CTest.
function(bellman_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main
                                        GTest::gmock)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "BELLMAN_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
