# tick + act of the deploy path on the HalfCheetah networks: p50, p99 and allocations. Times
# for the README need a quiet machine (and -DLANS_NATIVE=ON, as the other benchmarks' figures).
lans_add_benchmark(bench_deploy SOURCES bench_deploy.cpp)
target_include_directories(bench_deploy PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
