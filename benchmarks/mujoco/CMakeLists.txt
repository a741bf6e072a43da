# MuJoCo task throughput, raw and wrapped (needs libmujoco-dev).
if(LANS_BUILD_MUJOCO)
  include(${PROJECT_SOURCE_DIR}/examples/mujoco/lans_mujoco.cmake)
  lans_add_benchmark(bench_mujoco_steps SOURCES bench_mujoco_steps.cpp LIBS lans_mujoco)
endif()
