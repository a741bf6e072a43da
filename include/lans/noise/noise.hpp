/// @file noise.hpp
/// @brief The noise family A[ω] and the four noise policies.
#pragma once

#include "lans/noise/dae_masking.hpp"
#include "lans/noise/gaussian_noise.hpp"
#include "lans/noise/lans_masking.hpp"
#include "lans/noise/no_noise.hpp"
#include "lans/noise/noise_concepts.hpp"
#include "lans/noise/any_noise.hpp"
#include "lans/noise/noise_family.hpp"
