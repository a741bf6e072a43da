lans_add_benchmark(bench_renewal SOURCES bench_renewal.cpp)
target_include_directories(bench_renewal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
