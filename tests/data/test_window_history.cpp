// The WindowHistory concept: what a noise policy may read behind a batch's windows. Positive and
// negative cases, including the replay's own view.
#include "lans/data/window_history.hpp"

#include <doctest/doctest.h>

#include "lans/core/random.hpp"
#include "lans/data/observation.hpp"
#include "lans/sac/replay.hpp"
#include "lans/space/signaled_space.hpp"

namespace {

// Every member, with the scalar a float batch uses.
struct recorded {
  static constexpr bool available = true;
  [[nodiscard]] int delta(int, int, int) const { return 0; }
  [[nodiscard]] float value(int, int, int) const { return 0.0f; }
  [[nodiscard]] lans::episode_start start(int) const { return lans::episode_start::all_read; }
  [[nodiscard]] int window_start(int) const { return 0; }
  [[nodiscard]] int pre_episode_interval(int, lans::rng&) const { return 1; }
};

// The same, but saying it has no recordings.
struct recorded_but_unavailable : recorded {
  static constexpr bool available = false;
};

// Without the law for the time before a stationary start.
struct no_pre_episode {
  static constexpr bool available = true;
  [[nodiscard]] int delta(int, int, int) const { return 0; }
  [[nodiscard]] float value(int, int, int) const { return 0.0f; }
  [[nodiscard]] lans::episode_start start(int) const { return lans::episode_start::all_read; }
  [[nodiscard]] int window_start(int) const { return 0; }
};

// start() returning something that is not an episode_start.
struct start_is_a_string : recorded {
  [[nodiscard]] const char* start(int) const { return "all_read"; }
};

// No `available` member at all.
struct no_available_flag {
  [[nodiscard]] int delta(int, int, int) const { return 0; }
  [[nodiscard]] float value(int, int, int) const { return 0.0f; }
  [[nodiscard]] lans::episode_start start(int) const { return lans::episode_start::all_read; }
  [[nodiscard]] int window_start(int) const { return 0; }
  [[nodiscard]] int pre_episode_interval(int, lans::rng&) const { return 1; }
};

struct law {
  [[nodiscard]] int sample_interval(int, lans::rng&) const { return 2; }
};

using space = lans::signaled_space<2, 1>;
using batch = lans::sac::replay_batch<space, 1, 1>;

}  // namespace

static_assert(lans::WindowHistory<recorded, float>);
static_assert(lans::WindowHistory<recorded, double>, "a float value converts to a double batch's scalar");
static_assert(lans::WindowHistory<lans::sac::replay_window_history<batch, law>, float>,
              "the replay's view of a sampled batch is a WindowHistory");
static_assert(!lans::WindowHistory<lans::no_window_history, float>, "no_window_history has no recordings");
static_assert(!lans::WindowHistory<recorded_but_unavailable, float>);
static_assert(!lans::WindowHistory<no_pre_episode, float>);
static_assert(!lans::WindowHistory<start_is_a_string, float>);
static_assert(!lans::WindowHistory<no_available_flag, float>);
static_assert(!lans::no_window_history::available);

TEST_CASE("the replay's window history reads the law it was given for time before an episode") {
  const batch b;
  const law l;
  const lans::sac::replay_window_history<batch, law> h(b, l);
  lans::rng g(3);
  CHECK(h.pre_episode_interval(0, g) == 2);
}
