add_executable(custom_amdp main.cpp)
target_link_libraries(custom_amdp PRIVATE lans::lans lans_dev_flags)
add_test(NAME example_custom_amdp COMMAND custom_amdp)
set_tests_properties(example_custom_amdp PROPERTIES LABELS "example")
