foreach(t async_env at_omega per_channel amdp_concepts)
  lans_add_test(test_amdp_${t} SOURCES test_${t}.cpp)
endforeach()
target_include_directories(test_amdp_at_omega PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../data)
