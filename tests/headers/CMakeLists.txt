# The headers on their own: each public header compiles alone (a build target), and the umbrella
# lans/lans.hpp reaches every public one (a test).
include(${PROJECT_SOURCE_DIR}/cmake/lans_header_check.cmake)
# Not in the sanitized build: whether a header compiles alone does not depend on instrumentation, both
# builds use the same standard library, and the sanitized one would pay about two minutes for it.
if(NOT LANS_SANITIZE)
  lans_add_header_check(lans_headers_self_contained ROOT ${PROJECT_SOURCE_DIR}/include GLOB "lans/*.hpp"
                        LIBS lans::lans)
endif()

get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
add_test(NAME headers_umbrella
  COMMAND ${CMAKE_COMMAND}
    -DCXX=${CMAKE_CXX_COMPILER}
    -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
    -DINCLUDES=${PROJECT_SOURCE_DIR}/include$<SEMICOLON>${_eigen_inc}
    -DUMBRELLA=lans/lans.hpp
    # Test tooling, not for programs: a process-wide plan that makes file calls fail.
    -DNOT_IN_UMBRELLA=lans/testing/fault_injection.hpp
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_umbrella.cmake)
set_tests_properties(headers_umbrella PROPERTIES LABELS "compile" TIMEOUT 120)

# The test tree mirrors the include tree: one test file a public header.
add_test(NAME headers_test_mirror
  COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -DTESTS_DIR=${PROJECT_SOURCE_DIR}/tests
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_test_mirror.cmake)

# The include graph runs one way: each folder on a floor, includes only to lower floors (deploy/ never
# reaches sac/).
add_test(NAME headers_layers
  COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
