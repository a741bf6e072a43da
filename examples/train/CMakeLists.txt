find_package(CLI11 REQUIRED)
add_executable(lans-train lans_train.cpp)
target_link_libraries(lans-train PRIVATE lans::lans lans_dev_flags CLI11::CLI11)
if(LANS_BUILD_MUJOCO)
  include(${PROJECT_SOURCE_DIR}/examples/mujoco/lans_mujoco.cmake)
  target_link_libraries(lans-train PRIVATE lans_mujoco)
  target_compile_definitions(lans-train PRIVATE LANS_TRAIN_WITH_MUJOCO)
endif()

if(LANS_BUILD_TESTS)
  # The training program end to end: kill -9 and resume reproduces the uninterrupted run; bad input
  # and bad checkpoints exit non-zero, name the value or file and change nothing.
  set(_program_tests ${PROJECT_SOURCE_DIR}/tests/program)
  add_test(NAME program_resume COMMAND bash ${_program_tests}/program_resume.sh $<TARGET_FILE:lans-train>
                                       ${CMAKE_CURRENT_BINARY_DIR}/test_resume)
  add_test(NAME program_bad_input COMMAND bash ${_program_tests}/program_bad_input.sh $<TARGET_FILE:lans-train>
                                          ${CMAKE_CURRENT_BINARY_DIR}/test_bad_input)
  # Clean stops (SIGTERM, SIGINT, --time-limit), divergence and extension.
  add_test(NAME program_stop COMMAND bash ${_program_tests}/program_stop.sh $<TARGET_FILE:lans-train>
                                     ${CMAKE_CURRENT_BINARY_DIR}/test_stop)
  # fit-renewal: a generated log's laws round-trip through the --renewal string; bad logs exit 2.
  add_test(NAME program_fit_renewal COMMAND bash ${_program_tests}/program_fit_renewal.sh $<TARGET_FILE:lans-train>
                                            ${CMAKE_CURRENT_BINARY_DIR}/test_fit_renewal)
  set_tests_properties(program_fit_renewal PROPERTIES LABELS "program" TIMEOUT 300)
  # A full disk: status 74 naming the operation, file and reason; resumes once freed.
  add_test(NAME program_storage COMMAND bash ${_program_tests}/program_storage.sh $<TARGET_FILE:lans-train>
                                        ${CMAKE_CURRENT_BINARY_DIR}/test_storage)
  set_tests_properties(program_storage PROPERTIES LABELS "program" TIMEOUT 300 SKIP_RETURN_CODE 77)
  # replay-log: a simulated episode's log replayed through the deploy path gives evaluate's
  # actions exactly; bad logs and options exit 2 with nothing written.
  add_test(NAME program_replay_log COMMAND bash ${_program_tests}/program_replay_log.sh $<TARGET_FILE:lans-train>
                                           ${CMAKE_CURRENT_BINARY_DIR}/test_replay_log)
  set_tests_properties(program_replay_log PROPERTIES LABELS "program" TIMEOUT 300)
  # status: fresh -> partial -> done and restart from the files alone, --json parsed; bad directories
  # exit 2 naming them; diagnose's diagnostics.json holds the text's numbers at full precision.
  add_test(NAME program_status COMMAND bash ${_program_tests}/program_status.sh $<TARGET_FILE:lans-train>
                                       ${CMAKE_CURRENT_BINARY_DIR}/test_status)
  set_tests_properties(program_status PROPERTIES LABELS "program" TIMEOUT 300)
  set_tests_properties(program_resume PROPERTIES LABELS "slow;program" TIMEOUT 900)
  set_tests_properties(program_stop PROPERTIES LABELS "slow;program" TIMEOUT 900)
  set_tests_properties(program_bad_input PROPERTIES LABELS "program" TIMEOUT 300)
endif()
