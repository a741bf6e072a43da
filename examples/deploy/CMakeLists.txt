# The deploy example (issue 18): a plant, sensor threads at their own rates and a 50 Hz control loop on
# real clocks; a log, the laws fitted from it, and a policy trained on them run live.
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
add_executable(deploy main.cpp)
target_link_libraries(deploy PRIVATE lans::lans lans_dev_flags CLI11::CLI11 Threads::Threads)

if(LANS_BUILD_TESTS)
  # A short run end to end (about 30 s): the log, the fit against the requested rates and against
  # lans-train fit-renewal on the same log, the live run's counters, a saved policy loaded with --run.
  add_test(NAME program_deploy_example
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy.sh $<TARGET_FILE:deploy>
                   $<TARGET_FILE:lans-train> ${CMAKE_CURRENT_BINARY_DIR}/test_deploy)
  set_tests_properties(program_deploy_example PROPERTIES LABELS "program" TIMEOUT 120)
endif()
