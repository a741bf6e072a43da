add_executable(async_rollout main.cpp)
target_link_libraries(async_rollout PRIVATE lans::lans lans_dev_flags)
add_test(NAME example_async_rollout COMMAND async_rollout --steps 100000)
set_tests_properties(example_async_rollout PROPERTIES LABELS "example")
