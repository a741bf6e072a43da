/// @file policy.hpp
/// @brief A trained policy as a file of its own: `saved_policy` (actor, input layout, action box,
/// source), `save_policy`/`load_policy` (a policy file or a training checkpoint), docs/deploy.md.
#pragma once

#include "lans/policy/checkpoint_head.hpp"
#include "lans/policy/policy_concepts.hpp"
#include "lans/policy/policy_file.hpp"
#include "lans/policy/saved_policy.hpp"
