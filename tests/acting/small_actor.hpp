// A small actor for the acting tests: the paper's architecture with narrow layers.
#pragma once

#include "lans/nn/actor.hpp"

namespace lans_test {
struct small_actor_spec : lans::nn::actor_spec {
  static constexpr int embed = 8, gru_hidden = 8, mlp_hidden = 16;
};
using small_actor = lans::nn::actor<float, small_actor_spec>;
}  // namespace lans_test
