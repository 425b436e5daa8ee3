# Benchmarks: executables here, run side by side with Python peers by bench/run-*.sh.
add_executable(bench_paths bench_paths.cpp)
target_link_libraries(bench_paths PRIVATE lunarsite::lunarsite)
lunarsite_warnings(bench_paths)
