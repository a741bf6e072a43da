# Unit tests of include/lans/nn, one per header.
lans_add_test(test_nn_dense SOURCES test_dense.cpp)
lans_add_test(test_nn_relu SOURCES test_relu.cpp)
lans_add_test(test_nn_concat SOURCES test_concat.cpp)
lans_add_test(test_nn_sequential SOURCES test_sequential.cpp)
lans_add_test(test_nn_gru SOURCES test_gru.cpp)
lans_add_test(test_nn_backbone SOURCES test_backbone.cpp)
lans_add_test(test_nn_actor SOURCES test_actor.cpp)
lans_add_test(test_nn_critic SOURCES test_critic.cpp)
lans_add_test(test_nn_adam SOURCES test_adam.cpp)
lans_add_test(test_nn_grad_clip SOURCES test_grad_clip.cpp)
lans_add_test(test_nn_polyak SOURCES test_polyak.cpp)
lans_add_test(test_nn_parallel SOURCES test_parallel.cpp)
lans_add_test(test_nn_serialize SOURCES test_serialize.cpp)
lans_add_test(test_nn_layer_concepts SOURCES test_layer_concepts.cpp)
lans_add_test(test_nn_network_concepts SOURCES test_network_concepts.cpp)
lans_add_test(test_nn_grad_mode SOURCES test_grad_mode.cpp)
lans_add_test(test_nn_types SOURCES test_types.cpp)
lans_add_test(test_nn_umbrella SOURCES test_nn.cpp)
lans_add_test(test_nn_malloc_tuning SOURCES test_malloc_tuning.cpp)
lans_add_test(test_nn_product_blocking SOURCES test_product_blocking.cpp)
lans_add_test(test_nn_detail_gemm SOURCES detail/test_gemm.cpp)
lans_add_test(test_nn_detail_gemm_bf16 SOURCES detail/test_gemm_bf16.cpp)
lans_add_test(test_nn_detail_batch_halves SOURCES detail/test_batch_halves.cpp)
lans_add_test(test_nn_detail_gru_gates SOURCES detail/test_gru_gates.cpp)

# A spec with a non-positive size must fail with the backbone's own message.
lans_add_compile_test(test_nn_spec_ko compile_fail_bad_spec.cpp KO REGEX "Spec::gru_hidden must be positive")
lans_add_compile_test(test_nn_spec_ok compile_ok_spec.cpp OK)

if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false -Wmaybe-uninitialized positives inside Eigen's SIMD packet code.
  foreach(t IN ITEMS dense relu concat sequential gru backbone actor critic adam grad_clip polyak parallel
                 serialize layer_concepts network_concepts grad_mode types umbrella malloc_tuning product_blocking
                 detail_gemm detail_gemm_bf16 detail_batch_halves detail_gru_gates)
    target_compile_options(test_nn_${t} PRIVATE -Wno-maybe-uninitialized)
  endforeach()
  # test_actor replaces the global operator new/delete (allocation counting), which GCC 12 flags as
  # mismatched; with -march=native its throwing eigen_assert also exposes an Eigen AVX-512 false positive.
  target_compile_options(test_nn_actor PRIVATE -Wno-mismatched-new-delete -Wno-uninitialized)
endif()
