# The installed package: Bellman::bellman (every library, and the umbrella header
# <bellman/bellman.h>) beside the libraries marked PACKAGE in their folders, the
# bellman command, and lib/cmake/Bellman with BellmanConfig.cmake, its version file,
# the exported targets and the find modules of the LP solvers.
include(CMakePackageConfigHelpers)

get_property(bellman_package_targets GLOBAL PROPERTY BELLMAN_PACKAGE_TARGETS)
set(bellman_package_uses)
foreach(name ${bellman_package_targets})
  list(APPEND bellman_package_uses bellman::${name})
endforeach()
add_library(bellman_everything INTERFACE)
target_sources(bellman_everything INTERFACE FILE_SET HEADERS BASE_DIRS ${BELLMAN_INCLUDE_DIR}
               FILES ${BELLMAN_INCLUDE_DIR}/bellman/bellman.h)
target_link_libraries(bellman_everything INTERFACE ${bellman_package_uses})
bellman_package_target(bellman_everything bellman USES ${bellman_package_uses})
list(APPEND bellman_package_targets bellman)

# What a consumer of each target must find: the FINDS of the target and of every
# Bellman library below it. Written into BellmanConfig.cmake as one list per target,
# so that asking for Bellman::planning alone finds neither Ceres nor an LP solver.
function(bellman_package_closure name out)
  set(finds)
  set(pending ${name})
  set(seen)
  while(pending)
    list(POP_FRONT pending current)
    if(current IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${current})
    get_property(current_finds GLOBAL PROPERTY BELLMAN_PACKAGE_FINDS_${current})
    get_property(current_uses GLOBAL PROPERTY BELLMAN_PACKAGE_USES_${current})
    list(APPEND finds ${current_finds})
    list(APPEND pending ${current_uses})
  endwhile()
  list(REMOVE_DUPLICATES finds)
  set(${out} "${finds}" PARENT_SCOPE)
endfunction()

set(BELLMAN_PACKAGE_FINDS "")
foreach(name ${bellman_package_targets})
  bellman_package_closure(${name} finds)
  string(APPEND BELLMAN_PACKAGE_FINDS "set(_bellman_finds_${name} \"${finds}\")\n")
endforeach()
set(BELLMAN_PACKAGE_TARGETS "${bellman_package_targets}")

if(NOT BELLMAN_INSTALL)
  return()
endif()
set(bellman_config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/Bellman)
configure_package_config_file(cmake/BellmanConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/BellmanConfig.cmake
                              INSTALL_DESTINATION ${bellman_config_dir})
# 0.x: a new minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/BellmanConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(EXPORT BellmanTargets NAMESPACE Bellman:: DESTINATION ${bellman_config_dir})
# The find modules of our own (cmake/Find<Package>.cmake) that the config needs for
# the packages this build links: GLPK and CLP, when their backends are built.
bellman_package_closure(bellman bellman_finds)
set(bellman_find_modules)
foreach(package ${bellman_finds})
  if(EXISTS ${PROJECT_SOURCE_DIR}/cmake/Find${package}.cmake)
    list(APPEND bellman_find_modules ${PROJECT_SOURCE_DIR}/cmake/Find${package}.cmake)
  endif()
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/BellmanConfig.cmake
              ${PROJECT_BINARY_DIR}/BellmanConfigVersion.cmake ${bellman_find_modules}
        DESTINATION ${bellman_config_dir})
