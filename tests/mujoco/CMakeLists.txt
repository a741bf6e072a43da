# Tests of the MuJoCo tasks; they need libmujoco-dev (LANS_BUILD_MUJOCO).
if(LANS_BUILD_MUJOCO)
  include(${PROJECT_SOURCE_DIR}/examples/mujoco/lans_mujoco.cmake)
  lans_add_test(test_mujoco_tasks SOURCES test_mujoco_tasks.cpp LIBS lans_mujoco)
endif()
