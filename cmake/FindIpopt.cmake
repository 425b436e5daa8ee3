# FindIpopt: Ipopt through pkg-config (Debian's coinor-libipopt-dev ships ipopt.pc).
# Defines the imported target Ipopt::Ipopt. ipopt.pc links -llapack -lblas, which
# come from liblapack-dev and libblas-dev.
include(FindPackageHandleStandardArgs)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(PC_IPOPT QUIET IMPORTED_TARGET GLOBAL ipopt)
endif()
find_package_handle_standard_args(Ipopt
  REQUIRED_VARS PC_IPOPT_FOUND PC_IPOPT_LIBRARIES
  VERSION_VAR PC_IPOPT_VERSION)
if(Ipopt_FOUND AND NOT TARGET Ipopt::Ipopt)
  add_library(Ipopt::Ipopt INTERFACE IMPORTED)
  target_link_libraries(Ipopt::Ipopt INTERFACE PkgConfig::PC_IPOPT)
  # Ipopt's headers are third-party: include them as SYSTEM.
  set_target_properties(Ipopt::Ipopt PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${PC_IPOPT_INCLUDE_DIRS}")
endif()
