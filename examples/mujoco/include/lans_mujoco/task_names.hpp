/// @file task_names.hpp
/// @brief The MuJoCo suite's names (`async-halfcheetah`, …), without MuJoCo: what the registry
/// (tasks.hpp) names its tasks, and what a program built without MuJoCo (the deploy example) knows of
/// the suite, so that it refuses a MuJoCo run for what it is.
#pragma once

#include <array>
#include <string_view>

namespace lans_mujoco {

/// @brief `async-halfcheetah`: its name in `--env` and config.txt.
inline constexpr std::string_view halfcheetah_name = "async-halfcheetah";
/// @brief `async-hopper`: its name in `--env` and config.txt.
inline constexpr std::string_view hopper_name = "async-hopper";
/// @brief `async-walker2d`: its name in `--env` and config.txt.
inline constexpr std::string_view walker2d_name = "async-walker2d";
/// @brief `async-ant`: its name in `--env` and config.txt.
inline constexpr std::string_view ant_name = "async-ant";
/// @brief `async-reacher`: its name in `--env` and config.txt.
inline constexpr std::string_view reacher_name = "async-reacher";
/// @brief `async-ant-nocontact`: its name in `--env` and config.txt.
inline constexpr std::string_view ant_nocontact_name = "async-ant-nocontact";

/// @brief The suite's names, in the paper's order (`async-ant-nocontact` last, an option of Ant): the
/// order of `registry` (tasks.hpp).
inline constexpr std::array<std::string_view, 6> task_names{
    halfcheetah_name, hopper_name, walker2d_name, ant_name, reacher_name, ant_nocontact_name};

}  // namespace lans_mujoco
