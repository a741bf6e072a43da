find_package(benchmark REQUIRED)

# lans_add_benchmark(<name> SOURCES <files...> [LIBS <targets...>])
function(lans_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE lans::lans lans_dev_flags benchmark::benchmark ${ARG_LIBS})
endfunction()

foreach(dir amdp noise nn sac mujoco renewal deploy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
