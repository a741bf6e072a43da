// Actors of the policy tests: the library's actor with small networks, over a chosen scalar.
#pragma once

#include "lans/nn/actor.hpp"

namespace lans_test {

struct tiny_actor_spec : lans::nn::actor_spec {
  static constexpr int embed = 4;
  static constexpr int gru_hidden = 6;
  static constexpr int mlp_hidden = 8;
  static constexpr int mlp_layers = 1;
};

template <class T>
using tiny_actor = lans::nn::actor<T, tiny_actor_spec>;

}  // namespace lans_test
