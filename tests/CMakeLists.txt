find_package(GTest REQUIRED)
include(GoogleTest)

# lunarsite_test(NAME LABEL sources...): one GoogleTest executable, discovered by ctest.
function(lunarsite_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lunarsite::lunarsite GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  lunarsite_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

lunarsite_test(test_version unit test_version.cpp)

set(consumer_flags "")
if(LUNARSITE_SANITIZE)
  set(consumer_flags "-fsanitize=address,undefined")
elseif(LUNARSITE_SANITIZE_THREAD)
  set(consumer_flags "-fsanitize=thread")
endif()
add_test(NAME consumer_project
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${consumer_flags}")
set_tests_properties(consumer_project PROPERTIES LABELS integration)
lunarsite_test(test_paths_cases unit test_paths_cases.cpp)
lunarsite_test(test_paths_random unit test_paths_random.cpp)
lunarsite_test(test_predicates_graph unit test_predicates_graph.cpp)
lunarsite_test(test_transcription unit test_transcription.cpp)
lunarsite_test(test_vertical_descent unit test_vertical_descent.cpp)
lunarsite_test(test_reach slow test_reach.cpp)
target_compile_definitions(test_reach PRIVATE LUNARSITE_KKT_LIBRARY="$<TARGET_FILE:lunarsite_kkt>")
lunarsite_test(test_bearing_reach slow test_bearing_reach.cpp)
lunarsite_test(test_sensitivity slow test_sensitivity.cpp)
lunarsite_test(test_kkt unit test_kkt.cpp)
find_package(LAPACK REQUIRED)
target_link_libraries(test_kkt PRIVATE LAPACK::LAPACK)  # the reference for the solver's own Bunch-Kaufman
lunarsite_test(test_plan unit test_plan.cpp)
target_compile_definitions(test_plan PRIVATE LUNARSITE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# End-to-end tests of the CLI.
if(TARGET site_decider)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  foreach(group broken data outputs trajectory moving campaign)
    add_test(NAME cli_${group}
             COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli_tests.py
                     $<TARGET_FILE:site_decider> ${PROJECT_SOURCE_DIR} ${group})
    set_tests_properties(cli_${group} PROPERTIES LABELS integration)
  endforeach()
  set_tests_properties(cli_trajectory cli_moving PROPERTIES LABELS "integration;slow")
  if(TARGET lunarsite_terrain)
    add_test(NAME cli_terrain
             COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli_tests.py
                     $<TARGET_FILE:site_decider> ${PROJECT_SOURCE_DIR} terrain)
    set_tests_properties(cli_terrain PROPERTIES LABELS integration)
  endif()
endif()
lunarsite_test(test_adversarial unit test_adversarial.cpp)
find_package(Threads REQUIRED)
target_link_libraries(test_adversarial PRIVATE Threads::Threads)
if(TARGET lunarsite_terrain)  # lunar coordinates, catalogs, DEMs, GeoPackage (docs/terrain.md)
  lunarsite_test(test_terrain unit test_terrain.cpp)
  target_link_libraries(test_terrain PRIVATE lunarsite::terrain GDAL::GDAL)
endif()
