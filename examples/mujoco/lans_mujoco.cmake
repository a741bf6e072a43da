# Defines the INTERFACE target `lans_mujoco` (headers in include/, models in models/, MuJoCo linked).
# Included from examples/mujoco, tests/mujoco and benchmarks/mujoco; tests/ is configured before
# examples/, so whichever folder comes first creates the target and the others reuse it.
include_guard(GLOBAL)

find_package(mujoco REQUIRED)
# The imported target must be visible from every folder that links lans_mujoco.
set_target_properties(mujoco::mujoco PROPERTIES IMPORTED_GLOBAL TRUE)

# Debian's mujocoConfig (2.2.2-3) lists /usr/include/libqhull_r/ although libmujoco-dev does not need
# it and libqhull-dev is not a dependency; CMake rejects imported targets with missing include dirs.
get_target_property(_lans_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_lans_mj_kept "")
foreach(_dir IN LISTS _lans_mj_inc)
  if(EXISTS "${_dir}")
    list(APPEND _lans_mj_kept "${_dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_lans_mj_kept}")

# The headers in include/ are lans_mujoco_names's folder, the suite's names among them.
include(${CMAKE_CURRENT_LIST_DIR}/lans_mujoco_names.cmake)
add_library(lans_mujoco INTERFACE)
target_link_libraries(lans_mujoco INTERFACE lans_mujoco_names lans::lans mujoco::mujoco)
# Default model folder; LANS_MUJOCO_MODEL_DIR in the environment overrides it at run time.
target_compile_definitions(lans_mujoco INTERFACE LANS_MUJOCO_MODEL_DIR="${CMAKE_CURRENT_LIST_DIR}/models")
set(LANS_MUJOCO_MODEL_DIR "${CMAKE_CURRENT_LIST_DIR}/models" CACHE INTERNAL "Folder of the lans MuJoCo task models")
