# A tiny outside project that uses an installed lunarsite: the umbrella target, and each
# component alone, so that every component's exported link dependencies are exercised.
cmake_minimum_required(VERSION 3.20)
project(lunarsite_consumer LANGUAGES CXX)
find_package(lunarsite REQUIRED COMPONENTS lunarsite geometry ocp io)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lunarsite::lunarsite)
add_executable(consumer_geometry geometry_only.cpp)
target_link_libraries(consumer_geometry PRIVATE lunarsite::geometry)
add_executable(consumer_ocp ocp_only.cpp)
target_link_libraries(consumer_ocp PRIVATE lunarsite::ocp)
if(LUNARSITE_CONSUMER_TERRAIN)  # set by run.sh when the install has the terrain component
  find_package(lunarsite REQUIRED COMPONENTS terrain)
  add_executable(consumer_terrain terrain_only.cpp)
  target_link_libraries(consumer_terrain PRIVATE lunarsite::terrain)
endif()
