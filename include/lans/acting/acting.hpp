/// @file acting.hpp
/// @brief Running a policy in an AMDP: rollout collection, evaluation and the action map.
#pragma once

#include "lans/acting/action_map.hpp"
#include "lans/acting/collect.hpp"
#include "lans/acting/encoded_policy.hpp"
#include "lans/acting/evaluate.hpp"
#include "lans/acting/policy_concepts.hpp"
