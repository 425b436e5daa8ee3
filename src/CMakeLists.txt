find_package(nlohmann_json 3 REQUIRED)
configure_file(${PROJECT_SOURCE_DIR}/cmake/templates/version.hpp.in
               ${PROJECT_BINARY_DIR}/include/lunarsite/version.hpp @ONLY)

add_library(lunarsite STATIC
  version.cpp
  path.cpp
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
  collocation/mesh_refinement.cpp
  collocation/ocp_solver.cpp
  simulate.cpp
  reach.cpp
  scenario.cpp
  report/json.cpp
  report/figures.cpp
)
add_library(lunarsite::lunarsite ALIAS lunarsite)
target_include_directories(lunarsite PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(lunarsite PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(lunarsite PUBLIC cxx_std_17)
# Eigen appears in public headers; Ipopt, CGAL and yaml-cpp stay behind the .cpp files.
target_link_libraries(lunarsite
  PUBLIC Eigen3::Eigen
  PRIVATE Ipopt::Ipopt CGAL::CGAL yaml-cpp nlohmann_json::nlohmann_json)
lunarsite_warnings(lunarsite)
install(FILES ${PROJECT_BINARY_DIR}/include/lunarsite/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lunarsite)
