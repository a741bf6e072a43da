/// @file noise.hpp
/// @brief The noise policies applied to each sampled batch before a gradient step (Algorithm 1's
/// NOISESIMULATION), their run-time choice and configuration. A[ω] itself is `amdp/at_omega.hpp`.
#pragma once

#include "lans/noise/any_noise.hpp"
#include "lans/noise/dae_masking.hpp"
#include "lans/noise/gaussian_noise.hpp"
#include "lans/noise/lans_masking.hpp"
#include "lans/noise/no_noise.hpp"
#include "lans/noise/noise_concepts.hpp"
#include "lans/noise/noise_config.hpp"
