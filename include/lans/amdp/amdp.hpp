/// @file amdp.hpp
/// @brief The AMDP wrapper, its concept, per-channel renewal lists and the noise family A[ω].
#pragma once

#include "lans/amdp/amdp_concepts.hpp"
#include "lans/amdp/async_env.hpp"
#include "lans/amdp/at_omega.hpp"
#include "lans/amdp/per_channel.hpp"
