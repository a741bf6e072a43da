/// @file lans.hpp
/// @brief Umbrella header: every public header of lans.
///
/// The include graph runs one way (tests/headers/check_layers.cmake holds the floors): `core/` →
/// `space/`, `renewal/`, `nn/` (and `testing/`) → `env/` (tasks, their channel names, a registry by
/// name), `data/` (observations, batches, the input encoding) → `amdp/` (async_env, A[ω]), `noise/`
/// (batch noise policies), `logs/` (sensor logs and their channel feeds) → `acting/` (collection,
/// evaluation) → `policy/` (a trained policy as a file of its own), `analysis/` (curvature, Prop. 2) →
/// `sac/` (replay, agent, trainer, checkpoints) and `deploy/` (a policy on live readings or a replayed
/// log; never `sac/`) → `run/` (a training run's lifecycle in its directory).
#pragma once

#include "lans/acting/acting.hpp"
#include "lans/amdp/amdp.hpp"
#include "lans/analysis/analysis.hpp"
#include "lans/core/archive.hpp"
#include "lans/core/config.hpp"
#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/core/record_io.hpp"
#include "lans/core/summary.hpp"
#include "lans/data/data.hpp"
#include "lans/deploy/deploy.hpp"
#include "lans/env/channel_names.hpp"
#include "lans/env/environment_concepts.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/env/step_result.hpp"
#include "lans/env/task_registry.hpp"
#include "lans/logs/logs.hpp"
#include "lans/nn/nn.hpp"
#include "lans/noise/noise.hpp"
#include "lans/policy/policy.hpp"
#include "lans/renewal/renewal.hpp"
#include "lans/run/run.hpp"
#include "lans/sac/sac.hpp"
#include "lans/space/signaled_space.hpp"
#include "lans/space/space_concepts.hpp"
