/// @file lans.hpp
/// @brief Umbrella header: every public header of lans.
///
/// The include graph follows the data: `space/`, `env/`, `renewal/` → `data/` (observations, batches,
/// the input encoding) → `amdp/` (async_env, AsyncMdp, A[ω]) → `noise/` (batch noise policies) →
/// `acting/` (collection, evaluation) → `nn/` → `policy/` (a trained policy as a file of its own) →
/// `sac/` (replay, agent, trainer, checkpoints) and `deploy/` (a policy on live readings; never `sac/`) →
/// `analysis/` (curvature, Prop. 2) → `run/` (a training run's lifecycle in its directory).
#pragma once

#include "lans/acting/acting.hpp"
#include "lans/amdp/amdp.hpp"
#include "lans/analysis/analysis.hpp"
#include "lans/core/archive.hpp"
#include "lans/core/config.hpp"
#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/core/record_io.hpp"
#include "lans/data/data.hpp"
#include "lans/deploy/deploy.hpp"
#include "lans/env/environment_concepts.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/env/step_result.hpp"
#include "lans/nn/nn.hpp"
#include "lans/noise/noise.hpp"
#include "lans/policy/policy.hpp"
#include "lans/renewal/renewal.hpp"
#include "lans/run/run.hpp"
#include "lans/sac/sac.hpp"
#include "lans/space/signaled_space.hpp"
#include "lans/space/space_concepts.hpp"
