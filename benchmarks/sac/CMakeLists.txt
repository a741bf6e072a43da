# One full SAC gradient step (all passes, real losses) at the paper's shape. Build with
# -DLANS_NATIVE=ON -DLANS_OPENMP=ON for the figures in the README; compare with compare_torch.sh.
lans_add_benchmark(bench_sac_update SOURCES bench_sac_update.cpp)
target_include_directories(bench_sac_update PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
