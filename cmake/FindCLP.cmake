# FindCLP: the COIN-OR linear programming solver and its CoinUtils
# (Debian: coinor-libclp-dev, which pulls in coinor-libcoinutils-dev).
#
# Defines CLP_FOUND, CLP_VERSION, CLP_INCLUDE_DIR (the directory holding
# ClpSimplex.hpp, /usr/include/coin on Debian), CLP_LIBRARY, COINUTILS_LIBRARY and
# the imported target CLP::CLP, which carries both libraries and the include
# directory. pkg-config's `clp` module, when present, only provides hints.

find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(PC_CLP QUIET clp)
endif()

find_path(CLP_INCLUDE_DIR NAMES ClpSimplex.hpp
  HINTS ${PC_CLP_INCLUDE_DIRS}
  PATH_SUFFIXES coin coin-or)
find_library(CLP_LIBRARY NAMES Clp HINTS ${PC_CLP_LIBRARY_DIRS})
find_library(COINUTILS_LIBRARY NAMES CoinUtils HINTS ${PC_CLP_LIBRARY_DIRS})

if(CLP_INCLUDE_DIR AND EXISTS "${CLP_INCLUDE_DIR}/ClpConfig.h")
  file(STRINGS "${CLP_INCLUDE_DIR}/ClpConfig.h" _clp_version_line
       REGEX "^#define CLP_VERSION +\"[0-9.]+\"")
  string(REGEX REPLACE ".*\"([0-9.]+)\".*" "\\1" CLP_VERSION
                       "${_clp_version_line}")
  unset(_clp_version_line)
elseif(PC_CLP_VERSION)
  set(CLP_VERSION "${PC_CLP_VERSION}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CLP
  REQUIRED_VARS CLP_LIBRARY COINUTILS_LIBRARY CLP_INCLUDE_DIR
  VERSION_VAR CLP_VERSION)

if(CLP_FOUND AND NOT TARGET CLP::CLP)
  add_library(CLP::CLP UNKNOWN IMPORTED)
  set_target_properties(CLP::CLP PROPERTIES
    IMPORTED_LOCATION "${CLP_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CLP_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${COINUTILS_LIBRARY}")
endif()

mark_as_advanced(CLP_INCLUDE_DIR CLP_LIBRARY COINUTILS_LIBRARY)
