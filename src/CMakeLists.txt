find_package(nlohmann_json 3 REQUIRED)
configure_file(${PROJECT_SOURCE_DIR}/cmake/templates/version.hpp.in
               ${PROJECT_BINARY_DIR}/include/lunarsite/version.hpp @ONLY)

# The structured KKT solver: a shared library with the Pardiso ABI that Ipopt 3.11 loads at run
# time (docs/kkt-solver.md). lunarsite links it, so its consumers load it without any setting.
find_package(LAPACK REQUIRED)
find_package(MumpsSeq REQUIRED)
add_library(lunarsite_kkt SHARED kkt/stage_ldlt.cpp kkt/mumps_ldlt.cpp kkt/pardiso_abi.cpp)
add_library(lunarsite::kkt ALIAS lunarsite_kkt)
# Hidden visibility: it exports its C interface (structured_kkt.h) and, for the project's tests,
# StageLdlt, MumpsLdlt and bunch_kaufman_lower, but no instantiation of Eigen's templates, which a
# program with another Eigen would otherwise replace at load time; its calls to itself bind within it.
set_target_properties(lunarsite_kkt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      EXPORT_NAME kkt CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_options(lunarsite_kkt PRIVATE -fno-semantic-interposition)
target_include_directories(lunarsite_kkt PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(lunarsite_kkt PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lunarsite_kkt PRIVATE Eigen3::Eigen LAPACK::LAPACK MumpsSeq::dmumps)
lunarsite_warnings(lunarsite_kkt)
# The module Ipopt finds by its SONAME (libpardiso.so) once lunarsite has opened it by path.
add_library(lunarsite_pardiso MODULE kkt/pardiso_module.cpp)
set_target_properties(lunarsite_pardiso PROPERTIES NO_SONAME OFF PREFIX "lib"
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden)
target_link_options(lunarsite_pardiso PRIVATE "-Wl,-soname,libpardiso.so")
target_link_libraries(lunarsite_pardiso PRIVATE lunarsite_kkt)
lunarsite_warnings(lunarsite_pardiso)

# The library in components, each exporting only what it needs (docs/library.md):
#   lunarsite::geometry  contour, obstacles, visibility graph, Dijkstra, decision   (CGAL)
#   lunarsite::ocp       vehicle, dynamics, collocation, Ipopt adapter, reach        (Eigen, Ipopt, lunarsite::kkt)
#   lunarsite::io        scenario files and reports                                   (yaml-cpp, nlohmann/json)
#   lunarsite::lunarsite plan() and version(): all of the above
# Eigen appears in public headers; Ipopt, CGAL, yaml-cpp and nlohmann stay behind the .cpp files
# (static libraries still carry them as link-only dependencies).
function(lunarsite_component target export_name)
  add_library(${target} STATIC ${ARGN})
  add_library(lunarsite::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  lunarsite_warnings(${target})
endfunction()

lunarsite_component(lunarsite_geometry geometry
  contour.cpp path.cpp decision.cpp
  geometry/types.cpp geometry/predicates.cpp geometry/obstacle_set.cpp
  graph/dijkstra.cpp graph/visibility_graph.cpp)
find_package(Threads REQUIRED)
target_link_libraries(lunarsite_geometry PRIVATE CGAL::CGAL Threads::Threads)

lunarsite_component(lunarsite_ocp ocp
  vehicle.cpp dynamics.cpp simulate.cpp vertical_descent.cpp reach.cpp bearing_reach.cpp
  collocation/trajectory.cpp collocation/hermite_simpson.cpp collocation/hermite_simpson_defects.cpp
  collocation/hermite_simpson_compressed.cpp
  collocation/hermite_simpson_warm_start.cpp collocation/mesh_refinement.cpp collocation/ocp_solver.cpp
  collocation/quadrature_reduction.cpp collocation/time_warp.cpp
  nlp/ipopt_adapter.cpp nlp/kkt_layout.cpp nlp/kkt_select.cpp)
add_dependencies(lunarsite_ocp lunarsite_pardiso)
target_link_libraries(lunarsite_ocp PUBLIC Eigen3::Eigen PRIVATE Ipopt::Ipopt lunarsite_kkt ${CMAKE_DL_LIBS})

lunarsite_component(lunarsite_io io scenario.cpp yaml_input.cpp report/json.cpp report/figures.cpp)
target_link_libraries(lunarsite_io PUBLIC lunarsite_geometry lunarsite_ocp PRIVATE yaml-cpp nlohmann_json::nlohmann_json)

lunarsite_component(lunarsite lunarsite version.cpp plan.cpp footprint.cpp dispersion.cpp)
target_link_libraries(lunarsite PUBLIC lunarsite_geometry lunarsite_ocp lunarsite_io
                      PRIVATE yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
install(FILES ${PROJECT_BINARY_DIR}/include/lunarsite/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lunarsite)

# lunarsite::terrain: lunar coordinates, crater catalogs, DEM hazards and GeoPackage output
# (docs/terrain.md). Optional: it builds only where GDAL and PROJ are found, and then defines
# LUNARSITE_HAVE_TERRAIN for its consumers. The rest of lunarsite never needs it.
# (GDAL and PROJ are looked for in the top-level CMakeLists.txt, so their targets are seen everywhere.)
set(LUNARSITE_HAVE_TERRAIN OFF PARENT_SCOPE)
if(LUNARSITE_TERRAIN)
  if(GDAL_FOUND AND PROJ_FOUND)
    lunarsite_component(lunarsite_terrain terrain
      terrain/projection.cpp terrain/craters.cpp terrain/dem.cpp terrain/geopackage.cpp
      terrain/gdal_common.cpp terrain/terrain.cpp)
    target_link_libraries(lunarsite_terrain PUBLIC lunarsite PRIVATE GDAL::GDAL PROJ::proj Threads::Threads)
    target_compile_definitions(lunarsite_terrain PUBLIC LUNARSITE_HAVE_TERRAIN)
    set(LUNARSITE_HAVE_TERRAIN ON PARENT_SCOPE)
    message(STATUS "lunarsite: terrain component on (GDAL ${GDAL_VERSION}, PROJ ${PROJ_VERSION})")
  else()
    message(STATUS "lunarsite: terrain component off: GDAL and PROJ (libgdal-dev, libproj-dev) not found")
  endif()
endif()
