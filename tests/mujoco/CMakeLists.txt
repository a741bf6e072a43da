# Tests of the MuJoCo tasks; they need libmujoco-dev (LANS_BUILD_MUJOCO).
if(LANS_BUILD_MUJOCO)
  include(${PROJECT_SOURCE_DIR}/examples/mujoco/lans_mujoco.cmake)
  include(${PROJECT_SOURCE_DIR}/cmake/lans_header_check.cmake)
  # Not in the sanitized build, for the reason tests/headers gives.
  if(NOT LANS_SANITIZE)
    lans_add_header_check(lans_mujoco_headers_self_contained ROOT ${PROJECT_SOURCE_DIR}/examples/mujoco/include
                          GLOB "lans_mujoco/*.hpp" LIBS lans_mujoco)
  endif()
  lans_add_test(test_mujoco_tasks SOURCES test_mujoco_tasks.cpp LIBS lans_mujoco)
  lans_add_test(test_mujoco_registry SOURCES test_mujoco_registry.cpp LIBS lans_mujoco)
  lans_add_test(test_mujoco_custom_task SOURCES test_mujoco_custom_task.cpp LIBS lans_mujoco)
  # Long rollouts (a few seconds each in Release): kept out of the sanitized pass.
  lans_add_test(test_mujoco_random_returns SOURCES test_mujoco_random_returns.cpp LIBS lans_mujoco LABELS slow
                TIMEOUT 600)
  lans_add_test(test_mujoco_async SOURCES test_mujoco_async.cpp LIBS lans_mujoco LABELS slow TIMEOUT 600)
endif()
