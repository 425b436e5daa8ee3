# Benchmarks: executables here, run side by side with the Python peers of
# shared/anchors by bench/run-reach.sh and bench/run-paths.sh.
find_package(CLI11 REQUIRED)
foreach(b bench_paths bench_reach bench_paths_scenario bench_grid bench_bearing bench_footprint)
  add_executable(${b} ${b}.cpp)
  target_link_libraries(${b} PRIVATE lunarsite::lunarsite CLI11::CLI11)
  target_include_directories(${b} PRIVATE ${PROJECT_SOURCE_DIR}/apps)  # number_checks.hpp
  lunarsite_warnings(${b})
endforeach()
target_include_directories(bench_bearing PRIVATE ${PROJECT_SOURCE_DIR}/src)  # footprint_common.hpp: the warped start
# The KKT solver's own benchmark: its internal header and the tests' KKT systems.
add_executable(bench_kkt bench_kkt.cpp)
target_link_libraries(bench_kkt PRIVATE lunarsite::lunarsite lunarsite::kkt CLI11::CLI11)
target_include_directories(bench_kkt PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/apps)
lunarsite_warnings(bench_kkt)
if(TARGET lunarsite_terrain)  # DEM and catalog throughput against GDAL's own tools
  add_executable(bench_terrain bench_terrain.cpp)
  target_link_libraries(bench_terrain PRIVATE lunarsite::terrain GDAL::GDAL)
  lunarsite_warnings(bench_terrain)
endif()
