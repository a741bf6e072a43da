# The headers on their own: each public header compiles alone (a build target), and the umbrella
# lans/lans.hpp reaches every public one (a test).
include(${PROJECT_SOURCE_DIR}/cmake/lans_header_check.cmake)
lans_add_header_check(lans_headers_self_contained ROOT ${PROJECT_SOURCE_DIR}/include GLOB "lans/*.hpp"
                      LIBS lans::lans)

get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
add_test(NAME headers_umbrella
  COMMAND ${CMAKE_COMMAND}
    -DCXX=${CMAKE_CXX_COMPILER}
    -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
    -DINCLUDES=${PROJECT_SOURCE_DIR}/include$<SEMICOLON>${_eigen_inc}
    -DUMBRELLA=lans/lans.hpp
    # Test tooling, not for programs: a process-wide plan that makes file calls fail.
    -DNOT_IN_UMBRELLA=lans/core/fault_injection.hpp
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_umbrella.cmake)
set_tests_properties(headers_umbrella PROPERTIES LABELS "compile" TIMEOUT 120)
