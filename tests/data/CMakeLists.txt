foreach(t observation sequence_batch imputation input_encoding input_layout window_history rollout)
  lans_add_test(test_data_${t} SOURCES test_${t}.cpp)
endforeach()
