# Unit tests of include/lans/nn, one per header.
lans_add_test(test_nn_dense SOURCES test_dense.cpp)
lans_add_test(test_nn_relu SOURCES test_relu.cpp)
lans_add_test(test_nn_concat SOURCES test_concat.cpp)
lans_add_test(test_nn_sequential SOURCES test_sequential.cpp)
lans_add_test(test_nn_gru SOURCES test_gru.cpp)
lans_add_test(test_nn_backbone SOURCES test_backbone.cpp)
lans_add_test(test_nn_actor SOURCES test_actor.cpp)
lans_add_test(test_nn_critic SOURCES test_critic.cpp)
