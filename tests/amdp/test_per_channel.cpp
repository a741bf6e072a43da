#include "lans/amdp/per_channel.hpp"

#include <doctest/doctest.h>

#include "lans/renewal/renewal.hpp"

using namespace lans::renewal;
using set = lans::per_channel<bernoulli, periodic, discrete_gamma>;
static_assert(set::size == 3);
static_assert(lans::is_per_channel_v<set>);
static_assert(!lans::is_per_channel_v<bernoulli>);

TEST_CASE("per_channel: holds the processes in channel order") {
  const set s(bernoulli(0.5), periodic(2), discrete_gamma::paper());
  CHECK(std::get<0>(s.processes).rate() == 0.5);
  CHECK(std::get<1>(s.processes).period() == 2);
  CHECK(std::get<2>(s.processes).cap() == 4);
}
