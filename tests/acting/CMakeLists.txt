foreach(t collect evaluate encoded_policy action_map policy_concepts)
  lans_add_test(test_acting_${t} SOURCES test_${t}.cpp)
endforeach()
