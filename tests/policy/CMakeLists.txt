foreach(t saved_policy policy_file checkpoint_head policy_concepts)
  lans_add_test(test_policy_${t} SOURCES test_${t}.cpp)
endforeach()
