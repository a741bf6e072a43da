# One full SAC gradient step (all passes, real losses) at the paper's shape. Build with
# -DLANS_NATIVE=ON -DLANS_OPENMP=ON for the figures in the README; compare with compare_torch.sh.
lans_add_benchmark(bench_sac_update SOURCES bench_sac_update.cpp)
target_include_directories(bench_sac_update PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
# The same step with Eigen's products everywhere (nn/detail/gemm.hpp's register tiles off): run it
# right after bench_sac_update for the tiles' ratio on this CPU.
lans_add_benchmark(bench_sac_update_eigen SOURCES bench_sac_update.cpp)
target_include_directories(bench_sac_update_eigen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(bench_sac_update_eigen PRIVATE LANS_GEMM_TILES=0)

# Incremental checkpoints at the paper's scale (HalfCheetah shape): ~1.5 M vs ~15 k frames of replay,
# and the projected share of checkpoints in a paper-scale run.
if(LANS_BUILD_MUJOCO)
  include(${PROJECT_SOURCE_DIR}/examples/mujoco/lans_mujoco.cmake)
  lans_add_benchmark(bench_checkpoint SOURCES bench_checkpoint.cpp LIBS lans_mujoco)
  target_include_directories(bench_checkpoint PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
endif()

# A test, not a benchmark: the pass-by-pass replica in nn/sac_passes.hpp computes agent::update's step.
if(LANS_BUILD_TESTS)
  find_package(doctest REQUIRED)  # imported targets are local to the folder that finds them
  lans_add_test(check_sac_passes SOURCES check_sac_passes.cpp LIBS benchmark::benchmark)
  target_include_directories(check_sac_passes PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
endif()
