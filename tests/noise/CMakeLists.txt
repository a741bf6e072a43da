foreach(t lans_masking dae_masking gaussian_noise no_noise noise_concepts noise_config any_noise)
  lans_add_test(test_noise_${t} SOURCES test_${t}.cpp)
  target_include_directories(test_noise_${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../data)
endforeach()
