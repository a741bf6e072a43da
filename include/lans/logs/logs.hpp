/// @file logs.hpp
/// @brief Logs of timestamped sensor readings: reading them, their renewal intervals, their feeds per
/// channel.
#pragma once

#include "lans/logs/channel_feeds.hpp"
#include "lans/logs/sensor_log.hpp"
