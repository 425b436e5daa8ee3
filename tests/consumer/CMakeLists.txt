# A tiny outside project that uses an installed lunarsite.
cmake_minimum_required(VERSION 3.20)
project(lunarsite_consumer LANGUAGES CXX)
find_package(lunarsite REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lunarsite::lunarsite)
