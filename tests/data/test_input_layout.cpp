// The run-time input layout a policy carries: its sizes, the layout of the networks alone, and the first
// difference named when a policy meets an AMDP of another shape.
#include "lans/data/input_layout.hpp"

#include <doctest/doctest.h>

#include <stdexcept>

using lans::input_layout;

namespace {
// Three channels of dimensions 2, 3, 1; two-dimensional actions, three of them in the history.
input_layout three_channels() { return input_layout{{2, 3, 1}, 2, 3, 0.25}; }
}  // namespace

TEST_CASE("input_layout sizes: values, one δ row a channel, then k actions") {
  const input_layout l = three_channels();
  CHECK(l.state_dim() == 6);
  CHECK(l.n_channels() == 3);
  CHECK(l.dim() == 6 + 3 + 3 * 2);
  const input_layout empty{};
  CHECK(empty.dim() == 0);
  CHECK(empty.n_channels() == 0);
}

TEST_CASE("input_layout::flat has exactly the requested features and no history") {
  for (const int features : {2, 5, 40}) {
    const input_layout l = input_layout::flat(features, 3);
    CHECK(l.dim() == features);
    CHECK(l.n_channels() == 1);
    CHECK(l.history == 0);
    CHECK(l.action_dim == 3);
  }
  CHECK_THROWS_WITH_AS(input_layout::flat(1, 3), "lans::input_layout::flat: features = 1 must be at least 2",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(input_layout::flat(4, 0),
                       "lans::input_layout::flat: action_dim = 0 must be at least 1", std::invalid_argument);
}

TEST_CASE("input_layout::mismatch names the first difference, in the order the input is laid out") {
  const input_layout policy = three_channels();
  CHECK(policy.mismatch(policy).empty());

  input_layout amdp = policy;
  amdp.channel_dims.push_back(4);
  CHECK(policy.mismatch(amdp) == "the policy reads 3 channels, the AMDP has 4");

  amdp = policy;
  amdp.channel_dims[1] = 5;
  CHECK(policy.mismatch(amdp) == "channel 1 has dimension 3 in the policy, 5 in the AMDP");

  amdp = policy;
  amdp.action_dim = 6;
  CHECK(policy.mismatch(amdp) == "the policy acts in 2 dimensions, the AMDP in 6");

  amdp = policy;
  amdp.history = 1;
  CHECK(policy.mismatch(amdp) == "the policy reads the last 3 actions (k), the AMDP's observation 1");

  // Two differences: the channel's comes first.
  amdp = policy;
  amdp.channel_dims[2] = 7;
  amdp.history = 0;
  CHECK(policy.mismatch(amdp) == "channel 2 has dimension 1 in the policy, 7 in the AMDP");
}

TEST_CASE("the δ scale is the policy's own: never a mismatch, but part of equality") {
  const input_layout policy = three_channels();
  input_layout other = policy;
  other.delta_scale = 1.0;
  CHECK(policy.mismatch(other).empty());
  CHECK_FALSE(policy == other);
  other.delta_scale = policy.delta_scale;
  CHECK(policy == other);
}
