# libFuzzer targets (configure with the 'fuzz' preset; run with scripts/run-fuzz).
foreach(f fuzz_scenario fuzz_planner)
  add_executable(${f} ${f}.cpp)
  target_link_libraries(${f} PRIVATE lunarsite::lunarsite)
  target_link_options(${f} PRIVATE -fsanitize=fuzzer)
  lunarsite_warnings(${f})
endforeach()
