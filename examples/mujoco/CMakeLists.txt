# The asynchronous MuJoCo benchmark suite (needs libmujoco-dev; the lans core does not).
if(LANS_BUILD_MUJOCO)
  include(${CMAKE_CURRENT_SOURCE_DIR}/lans_mujoco.cmake)
endif()
