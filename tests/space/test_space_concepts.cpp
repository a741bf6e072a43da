#include "lans/space/space_concepts.hpp"

#include <doctest/doctest.h>

#include <array>

#include "lans/space/signaled_space.hpp"

namespace {
struct user_space {
  static constexpr int n_channels = 1, dim = 4;
  static constexpr int channel_dim(int) { return 4; }
  static constexpr int offset(int) { return 0; }
  static constexpr std::array<int, 4> channel_of_coordinate{0, 0, 0, 0};
};
// What async_env also reads: without channel_of_coordinate a space must not satisfy the concept, or it
// would fail deep inside the wrapper instead of at the constraint.
struct missing_channel_of_coordinate {
  static constexpr int n_channels = 1, dim = 4;
  static constexpr int channel_dim(int) { return 4; }
  static constexpr int offset(int) { return 0; }
};
struct missing_offset {
  static constexpr int n_channels = 1, dim = 4;
  static constexpr int channel_dim(int) { return 4; }
};
}  // namespace

static_assert(lans::SignaledSpace<lans::signaled_space<1>>);
static_assert(lans::SignaledSpace<lans::signaled_space<3, 4, 1>>);
static_assert(lans::SignaledSpace<user_space>);
static_assert(!lans::SignaledSpace<missing_offset>);
static_assert(!lans::SignaledSpace<missing_channel_of_coordinate>);
static_assert(!lans::SignaledSpace<int>);

template <lans::SignaledSpace S>
int total_dim() {
  int d = 0;
  for (int i = 0; i < S::n_channels; ++i) d += S::channel_dim(i);
  return d;
}

TEST_CASE("SignaledSpace: channel dimensions add up to dim") {
  CHECK(total_dim<lans::signaled_space<3, 4, 1>>() == 8);
  CHECK(total_dim<user_space>() == user_space::dim);
}
