# Builds the libFuzzer target (when its sources changed) and runs it for RUNS inputs from the seed
# corpus. New inputs go to WORK, never into the repository's corpus. Fails on any crash, sanitizer
# report, input slower than 10 s or single allocation above 256 MB.
file(GLOB_RECURSE _deps ${SOURCE} ${CMAKE_CURRENT_LIST_DIR}/fuzz_loaders.hpp)
list(GET INCLUDES 0 _lans_inc)
file(GLOB_RECURSE _headers ${_lans_inc}/lans/*.hpp)
set(_stale FALSE)
if(NOT EXISTS ${OUT})
  set(_stale TRUE)
else()
  foreach(_f IN LISTS _deps _headers)
    if(${_f} IS_NEWER_THAN ${OUT})
      set(_stale TRUE)
    endif()
  endforeach()
endif()
if(_stale)
  set(_inc_flags)
  foreach(_i IN LISTS INCLUDES)
    list(APPEND _inc_flags -isystem ${_i})
  endforeach()
  # -isystem for Eigen only would be enough; lans' own headers get the same treatment for a simple line.
  execute_process(
    COMMAND ${CXX} -std=c++20 -O1 -g1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
            ${_inc_flags} ${SOURCE} -o ${OUT}
    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "building the libFuzzer target failed:\n${_out}${_err}")
  endif()
endif()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(
  COMMAND ${OUT} -runs=${RUNS} -seed=1 -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=256 -max_len=65536
          -print_final_stats=1 ${WORK} ${CORPUS}
  RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
string(REGEX MATCH "stat::number_of_executed_units: *[0-9]+" _units "${_err}")
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "libFuzzer found a problem (exit ${_rc}):\n${_err}")
endif()
message(STATUS "libFuzzer: ${_units}, no crash, hang or oversized allocation")
