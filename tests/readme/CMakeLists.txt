# The documentation's C++ code, compiled (and, where it is a whole program, run) as written: every ```cpp
# block of README.md, docs/*.md and examples/*/README.md must follow a line `<!-- compiled: NAME -->` and
# becomes readme_NAME.cpp in the build tree (names are unique across the pages). A block with `int main(`
# is a program and a test (readme_NAME); any other block is compiled as a translation unit of its own. A
# block that includes a `lans_mujoco/` header links the MuJoCo tasks (`lans_mujoco`, examples/mujoco) and
# is registered only when that target exists.
file(GLOB _doc_pages RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/docs/*.md
     ${PROJECT_SOURCE_DIR}/examples/*/README.md)
list(SORT _doc_pages)
set(_pages README.md ${_doc_pages})
foreach(_page IN LISTS _pages)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${_page})
endforeach()

# readme_NAME from the block's text; NEEDS_MUJOCO blocks link lans_mujoco.
function(lans_readme_add name src needs_mujoco)
  if(needs_mujoco AND NOT TARGET lans_mujoco)
    message(STATUS "tests/readme: readme_${name} needs the MuJoCo tasks (LANS_BUILD_MUJOCO); not built")
    return()
  endif()
  file(READ ${src} _code)
  if(_code MATCHES "(^|\n)int main\\(")
    add_executable(readme_${name} ${src})
    add_test(NAME readme_${name} COMMAND readme_${name})
    set_tests_properties(readme_${name} PROPERTIES LABELS "readme" TIMEOUT 300)
  else()
    add_library(readme_${name} OBJECT ${src})
  endif()
  target_link_libraries(readme_${name} PRIVATE lans::lans lans_dev_flags)
  if(needs_mujoco)
    target_link_libraries(readme_${name} PRIVATE lans_mujoco)
  endif()
  # A deferred call runs in the top-level directory: keep the program beside its source.
  get_filename_component(_dir ${src} DIRECTORY)
  set_target_properties(readme_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${_dir})
endfunction()

set(_names "")
foreach(_page IN LISTS _pages)
  file(READ ${PROJECT_SOURCE_DIR}/${_page} _text)
  # A C++ block under another info string would escape the test: ask for ```cpp.
  if(_text MATCHES "\n[ \t]*```[ \t]*(c\\+\\+|C\\+\\+|cxx|cc|hpp|h)[ \t]*\n")
    message(FATAL_ERROR "${_page} has a C++ block fenced as ```${CMAKE_MATCH_1}; fence it as ```cpp under a "
                        "`<!-- compiled: NAME -->` line so that tests/readme compiles it")
  endif()
  set(_rest "${_text}")
  set(_line 1)
  while(TRUE)
    string(FIND "${_rest}" "```cpp" _at)
    if(_at EQUAL -1)
      break()
    endif()
    string(SUBSTRING "${_rest}" 0 ${_at} _before)
    string(REGEX MATCHALL "\n" _nls "${_before}")
    list(LENGTH _nls _n)
    math(EXPR _line "${_line} + ${_n}")
    math(EXPR _from "${_at} + 6")
    string(SUBSTRING "${_rest}" ${_from} -1 _rest)
    string(FIND "${_before}" "\n" _nl REVERSE)
    math(EXPR _nl "${_nl} + 1")
    string(SUBSTRING "${_before}" ${_nl} -1 _indent)
    if(NOT _indent STREQUAL "")
      if(_indent MATCHES "^[ \t>]+$")
        message(FATAL_ERROR "${_page}:${_line}: an indented ```cpp fence; tests/readme compiles only blocks "
                            "fenced at the start of a line under `<!-- compiled: NAME -->`, so move it there")
      endif()
      continue()  # ```cpp inside a line of prose, not a fence
    endif()
    if(NOT _before MATCHES "(^|\n)<!-- compiled: ([a-z0-9_]+) -->\n$")
      message(FATAL_ERROR "${_page}:${_line}: a ```cpp block without a `<!-- compiled: NAME -->` line right "
                          "above its fence; tests/readme compiles every C++ block of the documentation as readme_NAME, "
                          "so give it one")
    endif()
    set(_name ${CMAKE_MATCH_2})
    if(_name IN_LIST _names)
      message(FATAL_ERROR "${_page}:${_line}: a second C++ block named `${_name}`; names must be unique")
    endif()
    list(APPEND _names ${_name})
    if(NOT _rest MATCHES "^\n")
      message(FATAL_ERROR "${_page}:${_line}: the info string of a ```cpp fence must be `cpp` alone")
    endif()
    string(SUBSTRING "${_rest}" 1 -1 _rest)
    string(FIND "${_rest}" "\n```" _end)
    if(_end EQUAL -1)
      message(FATAL_ERROR "${_page}:${_line}: the ```cpp block `${_name}` is never closed")
    endif()
    math(EXPR _end "${_end} + 1")
    string(SUBSTRING "${_rest}" 0 ${_end} _code)
    string(SUBSTRING "${_rest}" ${_end} -1 _rest)
    string(REGEX MATCHALL "\n" _nls "${_code}")
    list(LENGTH _nls _n)
    math(EXPR _line "${_line} + ${_n} + 1")

    set(_src ${CMAKE_CURRENT_BINARY_DIR}/readme_${_name}.cpp)
    file(WRITE ${_src}.new "// Generated from ${_page} by tests/readme/CMakeLists.txt; edit the page.\n${_code}")
    file(COPY_FILE ${_src}.new ${_src} ONLY_IF_DIFFERENT)
    if(_code MATCHES "#include [<\"]lans_mujoco/")
      # tests/ is configured before examples/, so whether lans_mujoco exists is asked at the end of the
      # top-level directory (the target is then made there).
      cmake_language(EVAL CODE "cmake_language(DEFER DIRECTORY [[${PROJECT_SOURCE_DIR}]] CALL lans_readme_add
        [[${_name}]] [[${_src}]] TRUE)")
    else()
      lans_readme_add(${_name} ${_src} FALSE)
    endif()
  endwhile()
endforeach()
if(NOT _names)
  message(FATAL_ERROR "the documentation has no ```cpp block; tests/readme expects at least one")
endif()

# Every ```sh block of the same pages parses (bash -n).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME docs_shell_blocks COMMAND ${Python3_EXECUTABLE} -B ${CMAKE_CURRENT_SOURCE_DIR}/check_shell_blocks.py
                                          ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs_shell_blocks PROPERTIES LABELS "readme" TIMEOUT 60)
endif()
