lans_add_test(test_sac_sac_spec SOURCES test_sac_spec.cpp)
lans_add_test(test_sac_replay SOURCES test_replay.cpp)
lans_add_test(test_sac_agent SOURCES test_agent.cpp)
lans_add_test(test_sac_trainer SOURCES test_trainer.cpp LABELS slow TIMEOUT 900)
target_include_directories(test_sac_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../amdp)

