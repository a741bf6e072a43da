# lans_add_header_check(<target> ROOT <include dir> GLOB <pattern relative to ROOT> LIBS <targets...>)
#
# Builds, as part of the default build, one translation unit per header under ROOT matching GLOB (in
# every subfolder). Each unit is nothing but that header included twice, so the build fails on a header
# that needs an include it does not write (a user who includes only it gets the error) and on a missing
# `#pragma once`; with LANS_WERROR, on a warning the header raises by itself. The tests' own files
# include many headers and cannot show the first two: an include another header brings in hides the
# missing one.
include_guard(GLOBAL)

function(lans_add_header_check target)
  cmake_parse_arguments(ARG "" "ROOT;GLOB" "LIBS" ${ARGN})
  file(GLOB_RECURSE headers RELATIVE ${ARG_ROOT} CONFIGURE_DEPENDS ${ARG_ROOT}/${ARG_GLOB})
  list(SORT headers)
  if(NOT headers)
    message(FATAL_ERROR "lans_add_header_check(${target}): no header matches ${ARG_ROOT}/${ARG_GLOB}")
  endif()
  set(units)
  foreach(header IN LISTS headers)
    string(MAKE_C_IDENTIFIER ${header} stem)
    set(unit ${CMAKE_CURRENT_BINARY_DIR}/${target}/${stem}.cpp)
    # file(CONFIGURE) rewrites the unit only when its text changes, so a reconfigure rebuilds nothing.
    file(CONFIGURE OUTPUT ${unit} CONTENT "#include <${header}>\n#include <${header}>\n" @ONLY)
    list(APPEND units ${unit})
  endforeach()
  add_library(${target} OBJECT ${units})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} lans_dev_flags)
endfunction()
