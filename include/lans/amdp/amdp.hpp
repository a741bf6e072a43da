/// @file amdp.hpp
/// @brief The AMDP wrapper, its observation, batches, imputation and network input.
#pragma once

#include "lans/amdp/async_env.hpp"
#include "lans/amdp/imputation.hpp"
#include "lans/amdp/input_builder.hpp"
#include "lans/amdp/observation.hpp"
#include "lans/amdp/per_channel.hpp"
#include "lans/amdp/sequence_batch.hpp"
