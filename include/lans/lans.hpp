/// @file lans.hpp
/// @brief Umbrella header: everything in lans.
#pragma once

#include "lans/amdp/amdp.hpp"
#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/env/environment_concepts.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/env/step_result.hpp"
#include "lans/noise/noise.hpp"
#include "lans/renewal/renewal.hpp"
#include "lans/space/signaled_space.hpp"
#include "lans/space/space_concepts.hpp"
