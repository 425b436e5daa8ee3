cmake_minimum_required(VERSION 3.20)
project(lunarsite VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Low-fuel lunar landing-site decision: reach, candidates, rover paths")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(LUNARSITE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LUNARSITE_BUILD_APPS "Build the site_decider CLI" ON)
option(LUNARSITE_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(LUNARSITE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LUNARSITE_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(LUNARSITE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)
option(LUNARSITE_TERRAIN "Build lunarsite::terrain (GDAL, PROJ) where they are found" ON)
option(LUNARSITE_PYTHON "Build the Python extension (pip install . sets it; docs/python.md)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(LunarsiteWarnings)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ipopt REQUIRED)            # cmake/FindIpopt.cmake, through pkg-config
find_package(CGAL REQUIRED)
find_package(yaml-cpp REQUIRED)
if(LUNARSITE_TERRAIN)  # optional: lunarsite::terrain builds only with both
  find_package(GDAL CONFIG QUIET)
  find_package(PROJ CONFIG QUIET)
endif()

if(LUNARSITE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(LUNARSITE_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(LUNARSITE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LUNARSITE_FUZZ needs clang (libFuzzer): use the 'fuzz' preset")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)
if(LUNARSITE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(LUNARSITE_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(LUNARSITE_PYTHON)
  add_subdirectory(python)
endif()
if(LUNARSITE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(LUNARSITE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install + exported package --------------------------------------------
include(CMakePackageConfigHelpers)
install(DIRECTORY include/lunarsite DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS lunarsite lunarsite_geometry lunarsite_ocp lunarsite_io lunarsite_kkt EXPORT lunarsiteTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS lunarsite_pardiso LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(LUNARSITE_HAVE_TERRAIN)  # its own export set: only its consumers need GDAL and PROJ
  install(TARGETS lunarsite_terrain EXPORT lunarsiteTerrainTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT lunarsiteTerrainTargets NAMESPACE lunarsite::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lunarsite)
endif()
install(EXPORT lunarsiteTargets NAMESPACE lunarsite::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lunarsite)
configure_package_config_file(cmake/lunarsiteConfig.cmake.in
        ${CMAKE_CURRENT_BINARY_DIR}/lunarsiteConfig.cmake
        INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lunarsite)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lunarsiteConfigVersion.cmake
        VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lunarsiteConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/lunarsiteConfigVersion.cmake
              cmake/FindIpopt.cmake cmake/FindMumpsSeq.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lunarsite)
