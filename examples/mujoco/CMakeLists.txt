# The asynchronous MuJoCo benchmark suite (needs libmujoco-dev; the lans core does not).
if(LANS_BUILD_MUJOCO)
  include(${CMAKE_CURRENT_SOURCE_DIR}/lans_mujoco.cmake)
  add_executable(lans_mujoco_rollout mujoco_rollout.cpp)
  target_link_libraries(lans_mujoco_rollout PRIVATE lans_mujoco lans_dev_flags)
endif()
