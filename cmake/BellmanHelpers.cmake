include(GNUInstallDirs)

# bellman_module(NAME [PACKAGE] DEPS... PRIVATE_DEPS... FINDS... TEST_DEPS...
#                EXCLUDE files...):
# the library of one folder, bellman::NAME, from every .cc in the folder that is not
# a test, a benchmark or listed in EXCLUDE (a program's main, say, or an LP backend
# that is not built: its header of the same name is left out as well); and, when
# tests are built, one GoogleTest executable NAME_tests from its *_test.cc files,
# registered with CTest. Sources are globbed with CONFIGURE_DEPENDS, so adding a file
# needs no CMake edit.
#
# PACKAGE makes the library part of the installed package: its headers (every .h of
# the folder) install under include/bellman/<folder>/ and the library is exported as
# Bellman::NAME (cmake/BellmanPackage.cmake). A header-only dependency that
# no installed header includes (Eigen, nlohmann_json) goes in PRIVATE_DEPS as
# $<BUILD_INTERFACE:...>: a static library exports its private dependencies as
# link-only ones, which a consumer would otherwise have to find for nothing. FINDS
# names the packages whose targets the library links otherwise (Ceres, GLPK): the
# installed BellmanConfig.cmake finds them for a consumer that asks for this library
# or one that depends on it, and for no other.
function(bellman_module name)
  cmake_parse_arguments(ARG "PACKAGE" "" "DEPS;PRIVATE_DEPS;FINDS;TEST_DEPS;EXCLUDE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  file(GLOB benchmarks CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
  file(GLOB headers CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  if(tests)
    list(REMOVE_ITEM sources ${tests})
  endif()
  if(benchmarks)
    list(REMOVE_ITEM sources ${benchmarks})
  endif()
  foreach(excluded ${ARG_EXCLUDE})
    list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/${excluded})
    string(REGEX REPLACE "\\.cc$" ".h" excluded_header ${excluded})
    list(REMOVE_ITEM headers ${excluded_header})
  endforeach()
  add_library(bellman_${name} ${sources})
  add_library(bellman::${name} ALIAS bellman_${name})
  target_include_directories(bellman_${name} PUBLIC $<BUILD_INTERFACE:${BELLMAN_INCLUDE_DIR}>)
  target_compile_features(bellman_${name} PUBLIC cxx_std_20)
  target_link_libraries(bellman_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  if(ARG_PACKAGE)
    # The headers are named through the build tree's include/bellman link, so that
    # their path below BASE_DIRS is the one they install to.
    file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
    list(TRANSFORM headers PREPEND ${BELLMAN_INCLUDE_DIR}/bellman/${folder}/)
    target_sources(bellman_${name} PUBLIC FILE_SET HEADERS BASE_DIRS ${BELLMAN_INCLUDE_DIR}
                   FILES ${headers})
    bellman_package_target(bellman_${name} ${name} FINDS ${ARG_FINDS}
                           USES ${ARG_DEPS} ${ARG_PRIVATE_DEPS})
  endif()
  if(BELLMAN_BUILD_TESTS AND tests)
    bellman_test(${name}_tests SOURCES ${tests} LIBS bellman::${name} ${ARG_TEST_DEPS})
  endif()
endfunction()

# bellman_package_target(TARGET NAME FINDS... USES...): installs TARGET with its
# header file set and exports it as Bellman::NAME; Bellman::NAME is also an alias in
# the build tree, so a project that adds Bellman as a subdirectory links the same
# names as one that finds the installed package. FINDS are the packages it links
# itself, USES its bellman:: dependencies (other entries are ignored), from which
# cmake/BellmanPackage.cmake works out what a consumer of NAME must find.
function(bellman_package_target target name)
  cmake_parse_arguments(ARG "" "" "FINDS;USES" ${ARGN})
  set(uses)
  foreach(dependency ${ARG_USES})
    if(dependency MATCHES "^bellman::(.+)$")
      list(APPEND uses ${CMAKE_MATCH_1})
    endif()
  endforeach()
  set_property(GLOBAL PROPERTY BELLMAN_PACKAGE_FINDS_${name} ${ARG_FINDS})
  set_property(GLOBAL PROPERTY BELLMAN_PACKAGE_USES_${name} ${uses})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(Bellman::${name} ALIAS ${target})
  if(BELLMAN_INSTALL)
    install(TARGETS ${target} EXPORT BellmanTargets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
            FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
  set_property(GLOBAL APPEND PROPERTY BELLMAN_PACKAGE_TARGETS ${name})
endfunction()

# bellman_test(NAME SOURCES... LIBS...): one GoogleTest executable registered with CTest.
function(bellman_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main
                                        GTest::gmock)
  # GoogleTest's and Eigen's templates make a test file take 15-20 s at -O3
  # and about half that at -O1; the code under test is in the libraries,
  # which keep the build type's flags.
  if(PROJECT_IS_TOP_LEVEL AND CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${name} PRIVATE -O1)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "BELLMAN_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
