/// @file data.hpp
/// @brief What the learner reads: observations, recorded rollouts, sequence batches, imputation and the
/// network-input encoding.
#pragma once

#include "lans/data/imputation.hpp"
#include "lans/data/input_encoding.hpp"
#include "lans/data/input_layout.hpp"
#include "lans/data/observation.hpp"
#include "lans/data/rollout.hpp"
#include "lans/data/sequence_batch.hpp"
