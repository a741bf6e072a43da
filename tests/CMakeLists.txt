find_package(doctest REQUIRED)
# CHECK_THROWS(expr) and friends cast expr to void: clang then neither warns about a discarded
# [[nodiscard]] result nor parses `T(std::numeric_limits<double>::infinity());` as a declaration.
add_compile_definitions(DOCTEST_CONFIG_VOID_CAST_EXPRESSIONS)

add_library(lans_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(lans_doctest_main PRIVATE doctest::doctest lans_dev_flags)

# lans_add_test(<name> SOURCES <files...> [LABELS <labels...>] [LIBS <targets...>])
# One executable per test file; labels let CI skip `slow` tests in the sanitized build.
function(lans_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:lans_doctest_main>)
  target_link_libraries(${name} PRIVATE lans::lans lans_dev_flags doctest::doctest ${ARG_LIBS})
  add_test(NAME ${name} COMMAND ${name})
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
  if(ARG_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  endif()
endfunction()

# lans_add_compile_test(<name> <source> OK|KO [REGEX <expected diagnostic>])
# Eigen-style _ok/_ko pairs: the _ok file must compile, the _ko file must fail with a diagnostic
# matching REGEX (so a _ko file that fails for an unrelated reason does not count).
function(lans_add_compile_test name source mode)
  cmake_parse_arguments(ARG "" "REGEX" "" ${ARGN})
  get_target_property(eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND}
      -DCXX=${CMAKE_CXX_COMPILER}
      -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/${source}
      -DINCLUDES=${PROJECT_SOURCE_DIR}/include$<SEMICOLON>${eigen_inc}
      -DMODE=${mode}
      "-DREGEX=${ARG_REGEX}"
      -P ${PROJECT_SOURCE_DIR}/tests/compile_fail/check_compile.cmake)
  set_tests_properties(${name} PROPERTIES LABELS "compile")
endfunction()

# One folder per include domain; each folder's CMakeLists.txt registers its own tests.
foreach(dir core testing space env renewal logs data amdp noise acting nn policy sac analysis run deploy mujoco headers compile_fail consumer readme tools fuzz format)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
