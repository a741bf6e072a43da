lans_add_benchmark(bench_noise SOURCES bench_noise.cpp)
target_include_directories(bench_noise PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
