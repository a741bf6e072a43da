# Fuzzing of the checkpoint and config loaders (label `fuzz`; seconds, not minutes). The seed corpus
# is tests/fuzz/corpus (regenerate with `fuzz_driver --write-seeds tests/fuzz/corpus` after a format
# change). Two runners of the same target (fuzz_loaders.hpp):
# - fuzz_loaders_mutate: a deterministic mutation driver built with the project's compiler, so it
#   also runs in the sanitized build;
# - fuzz_loaders_libfuzzer: libFuzzer with clang++ (Debian's clang 14 and libclang-rt-14-dev), ASan
#   and UBSan, a bounded number of runs, a per-input timeout and a cap on single allocations; only in
#   the unsanitized build, since it brings its own sanitizers.
add_executable(fuzz_driver fuzz_driver.cpp)
target_link_libraries(fuzz_driver PRIVATE lans::lans lans_dev_flags)
add_test(NAME fuzz_loaders_mutate COMMAND fuzz_driver ${CMAKE_CURRENT_SOURCE_DIR}/corpus 10000 1)
set_tests_properties(fuzz_loaders_mutate PROPERTIES LABELS "fuzz" TIMEOUT 300)

if(NOT LANS_SANITIZE)
  find_program(LANS_CLANGXX NAMES clang++-14 clang++)
  if(LANS_CLANGXX)
    get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
    add_test(NAME fuzz_loaders_libfuzzer
      COMMAND ${CMAKE_COMMAND}
        -DCXX=${LANS_CLANGXX}
        -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/fuzz_libfuzzer.cpp
        -DINCLUDES=${PROJECT_SOURCE_DIR}/include$<SEMICOLON>${_eigen_inc}
        -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fuzz_loaders_libfuzzer
        -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus
        -DWORK=${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_corpus
        -DRUNS=10000
        -P ${CMAKE_CURRENT_SOURCE_DIR}/run_libfuzzer.cmake)
    set_tests_properties(fuzz_loaders_libfuzzer PROPERTIES LABELS "fuzz" TIMEOUT 900)
  else()
    message(STATUS "lans: no clang++: fuzz_loaders_libfuzzer not registered (fuzz_loaders_mutate still runs)")
  endif()
endif()
