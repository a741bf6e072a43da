# The deploy example: a plant, sensor threads at their own rates and a control loop on real
# clocks; a log, the laws fitted from it, and a policy trained on them (or a lans-train run's) run live.
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
add_executable(deploy main.cpp)
target_link_libraries(deploy PRIVATE lans::lans lans_dev_flags CLI11::CLI11 Threads::Threads)
# The MuJoCo suite's names in every build, so that a MuJoCo run is refused for what it is without MuJoCo.
include(${PROJECT_SOURCE_DIR}/examples/mujoco/lans_mujoco_names.cmake)
target_link_libraries(deploy PRIVATE lans_mujoco_names)
# With MuJoCo, `deploy --run DIR` also runs a lans-train run on a MuJoCo task on that task's plant.
if(LANS_BUILD_MUJOCO)
  include(${PROJECT_SOURCE_DIR}/examples/mujoco/lans_mujoco.cmake)
  target_link_libraries(deploy PRIVATE lans_mujoco)
  target_compile_definitions(deploy PRIVATE LANS_DEPLOY_WITH_MUJOCO)
  set(_deploy_mujoco 1)
else()
  set(_deploy_mujoco 0)
endif()

if(LANS_BUILD_TESTS)
  # A short run end to end (about 30 s): the log, the fit against the requested rates and against
  # lans-train fit-renewal on the same log, the live run's counters, a saved policy loaded with --run.
  add_test(NAME program_deploy_example
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy.sh $<TARGET_FILE:deploy>
                   $<TARGET_FILE:lans-train> ${CMAKE_CURRENT_BINARY_DIR}/test_deploy)
  set_tests_properties(program_deploy_example PROPERTIES LABELS "program" TIMEOUT 120)
  # A tiny lans-train run on async-halfcheetah run live by `deploy --run DIR` (about a minute): the
  # task's channels, the live episodes, no refused reading, the latencies; bad run directories exit 2.
  # Skipped (77) in a build without MuJoCo, after checking that such a run is refused with exit 2.
  add_test(NAME program_deploy_mujoco
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy_mujoco.sh $<TARGET_FILE:deploy>
                   $<TARGET_FILE:lans-train> ${CMAKE_CURRENT_BINARY_DIR}/test_deploy_mujoco ${_deploy_mujoco})
  set_tests_properties(program_deploy_mujoco PROPERTIES LABELS "program" TIMEOUT 240 SKIP_RETURN_CODE 77)
endif()
