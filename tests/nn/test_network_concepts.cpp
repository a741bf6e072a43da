#include "lans/nn/network_concepts.hpp"

#include <doctest/doctest.h>

#include "lans/nn/actor.hpp"
#include "lans/nn/critic.hpp"

using namespace lans::nn;

namespace {
struct missing_mlp_layers {
  static constexpr int embed = 8, gru_hidden = 8, mlp_hidden = 8;
};
}  // namespace

static_assert(BackboneSpec<backbone_spec> && BackboneSpec<actor_spec> && BackboneSpec<critic_spec>);
static_assert(!BackboneSpec<missing_mlp_layers>);
static_assert(Network<backbone<float>> && Network<actor<double>> && Network<critic<float>>);
static_assert(!Network<vector<float>> && !Network<dense<float>>);

TEST_CASE("network concepts are compile-time checks") { CHECK(true); }
