/// @file sac.hpp
/// @brief Recurrent SAC and Algorithm 1: spec, replay, agent, trainer, checkpoints.
#pragma once

#include "lans/sac/agent.hpp"
#include "lans/sac/checkpoint.hpp"
#include "lans/sac/checkpoint_format.hpp"
#include "lans/sac/presets.hpp"
#include "lans/sac/replay.hpp"
#include "lans/sac/sac_spec.hpp"
#include "lans/sac/trainer.hpp"
