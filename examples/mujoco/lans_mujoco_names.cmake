# Defines the INTERFACE target `lans_mujoco_names`: the MuJoCo suite's names
# (lans_mujoco/task_names.hpp) for a program that must know them in a build without MuJoCo (the deploy
# example). It finds no MuJoCo; of the folder it puts on the include path, only task_names.hpp compiles
# without it.
include_guard(GLOBAL)

add_library(lans_mujoco_names INTERFACE)
target_include_directories(lans_mujoco_names INTERFACE ${CMAKE_CURRENT_LIST_DIR}/include)
