/// @file deploy.hpp
/// @brief A trained policy on live timestamped readings: `stream_observer` (readings → observations)
/// and `controller` (observations → actions), docs/deploy.md.
#pragma once

#include "lans/deploy/controller.hpp"
#include "lans/deploy/log_replay.hpp"
#include "lans/deploy/stream_observer.hpp"
