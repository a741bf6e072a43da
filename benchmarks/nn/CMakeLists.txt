# Neural core benchmarks. Numbers in the README need -DLANS_NATIVE=ON -DLANS_OPENMP=ON.
lans_add_benchmark(bench_nn SOURCES bench_nn.cpp)
# bench_nn.cpp includes ../peak_flops.hpp, ../ratio_main.hpp and tests/support/allocation_counter.hpp by
# relative path.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false -Wmaybe-uninitialized positives inside Eigen's AVX-512 packet code.
  target_compile_options(bench_nn PRIVATE -Wno-maybe-uninitialized)
endif()
# Whether bf16 products would make the step 1.4x faster (bench_bf16.cpp): its AVX512_BF16 code is
# compiled per function (target attributes) and runs only where CPUID reports the instruction, so it
# builds in every build.
lans_add_benchmark(bench_bf16 SOURCES bench_bf16.cpp)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(bench_bf16 PRIVATE -Wno-maybe-uninitialized)
endif()
# bench_nn with bf16 operands in every float product (LANS_GEMM_BF16, nn/detail/gemm_bf16.hpp), where the
# CPU has AVX512_BF16: the whole step timed in bf16, against bench_nn run alternately with it.
lans_add_benchmark(bench_nn_bf16 SOURCES bench_nn.cpp)
target_compile_definitions(bench_nn_bf16 PRIVATE LANS_GEMM_BF16=1)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(bench_nn_bf16 PRIVATE -Wno-maybe-uninitialized)
endif()
