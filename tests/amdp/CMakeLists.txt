foreach(t async_env imputation sequence_batch input_builder per_channel observation)
  lans_add_test(test_amdp_${t} SOURCES test_${t}.cpp)
endforeach()
