# Every C++ file of the tree is formatted by the root .clang-format (Debian's clang-format-14, installed
# by scripts/install-deps.sh). Not found means not installed: the test is registered anyway and fails.
find_program(LANS_CLANG_FORMAT NAMES clang-format-14 clang-format)
if(NOT LANS_CLANG_FORMAT)
  set(LANS_CLANG_FORMAT clang-format-14)
endif()
add_test(NAME format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh ${LANS_CLANG_FORMAT} ${PROJECT_SOURCE_DIR})
set_tests_properties(format PROPERTIES LABELS "format" TIMEOUT 120)
