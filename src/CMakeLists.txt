find_package(nlohmann_json 3 REQUIRED)
configure_file(${PROJECT_SOURCE_DIR}/cmake/templates/version.hpp.in
               ${PROJECT_BINARY_DIR}/include/lunarsite/version.hpp @ONLY)

# The structured KKT solver: a shared library with the Pardiso ABI that Ipopt 3.11 loads at run
# time (docs/kkt-solver.md). lunarsite links it, so its consumers load it without any setting.
find_package(LAPACK REQUIRED)
find_package(MumpsSeq REQUIRED)
add_library(lunarsite_kkt SHARED kkt/stage_ldlt.cpp kkt/mumps_ldlt.cpp kkt/pardiso_abi.cpp)
add_library(lunarsite::kkt ALIAS lunarsite_kkt)
set_target_properties(lunarsite_kkt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      EXPORT_NAME kkt)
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

add_library(lunarsite STATIC
  version.cpp
  path.cpp
  contour.cpp
  decision.cpp
  geometry/types.cpp
  geometry/predicates.cpp
  geometry/obstacle_set.cpp
  graph/dijkstra.cpp
  graph/visibility_graph.cpp
  vehicle.cpp
  dynamics.cpp
  collocation/trajectory.cpp
  collocation/hermite_simpson.cpp
  nlp/ipopt_adapter.cpp
  nlp/kkt_layout.cpp
  nlp/kkt_select.cpp
  collocation/mesh_refinement.cpp
  collocation/ocp_solver.cpp
  simulate.cpp
  reach.cpp
  plan.cpp
  scenario.cpp
  report/json.cpp
  report/figures.cpp
)
add_library(lunarsite::lunarsite ALIAS lunarsite)
add_dependencies(lunarsite lunarsite_pardiso)
target_include_directories(lunarsite PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(lunarsite PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(lunarsite PUBLIC cxx_std_17)
# Eigen appears in public headers; Ipopt, CGAL and yaml-cpp stay behind the .cpp files.
target_link_libraries(lunarsite
  PUBLIC Eigen3::Eigen
  PRIVATE Ipopt::Ipopt CGAL::CGAL yaml-cpp nlohmann_json::nlohmann_json lunarsite_kkt ${CMAKE_DL_LIBS})
lunarsite_warnings(lunarsite)
install(FILES ${PROJECT_BINARY_DIR}/include/lunarsite/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lunarsite)
