lans_add_benchmark(bench_async_env SOURCES bench_async_env.cpp)
target_include_directories(bench_async_env PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
