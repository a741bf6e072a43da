cmake_minimum_required(VERSION 3.20)
project(lans_consumer_add_subdirectory LANGUAGES CXX)
# As a subproject lans builds no tests, examples or benchmarks of its own.
add_subdirectory(${LANS_SOURCE_DIR} lans)
if(LANS_BUILD_TESTS OR LANS_BUILD_EXAMPLES OR LANS_BUILD_BENCHMARKS)
  message(FATAL_ERROR "lans options must default to OFF when lans is not the top-level project")
endif()
add_executable(consumer ../main.cpp)
target_link_libraries(consumer PRIVATE lans::lans)
