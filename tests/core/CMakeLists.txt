lans_add_test(test_core_random SOURCES test_random.cpp)
lans_add_test(test_core_error SOURCES test_error.cpp)
