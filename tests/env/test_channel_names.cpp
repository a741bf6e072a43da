#include "lans/env/channel_names.hpp"

#include <doctest/doctest.h>

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "lans/env/point_mass.hpp"

namespace {

// The point mass with its two channels named, as a MuJoCo task names its own.
template <class T>
struct named_point_mass : lans::point_mass<T> {
  static constexpr std::array<std::string_view, 2> channel_names{"body", "goal"};
};

// Names of the wrong count: not NamedChannels, so channel_names_of falls back to the indices.
struct miscounted : lans::point_mass<double> {
  static constexpr std::array<std::string_view, 3> channel_names{"a", "b", "c"};
};

}  // namespace

static_assert(lans::NamedChannels<named_point_mass<float>>);
static_assert(lans::NamedChannels<named_point_mass<double>>);
static_assert(!lans::NamedChannels<lans::point_mass<double>>, "the point mass does not name its channels");
static_assert(!lans::NamedChannels<miscounted>, "one name a channel");

TEST_CASE_TEMPLATE("channel_names_of: a task's own names, else the indices", T, float, double) {
  const auto named = lans::channel_names_of<named_point_mass<T>>();
  CHECK(named == std::array<std::string, 2>{"body", "goal"});
  const auto plain = lans::channel_names_of<lans::point_mass<T>>();
  CHECK(plain == std::array<std::string, 2>{"0", "1"});
  CHECK(lans::channel_names_of<miscounted>() == std::array<std::string, 2>{"0", "1"});
}

TEST_CASE("channel_index: a name first, then a decimal index below the count, else -1") {
  const std::vector<std::string> names{"body", "goal", "7"};
  CHECK(lans::channel_index("body", names) == 0);
  CHECK(lans::channel_index("goal", names) == 1);
  CHECK(lans::channel_index("1", names) == 1);
  // A channel named "7" is found by its name, though 7 is no index.
  CHECK(lans::channel_index("7", names) == 2);
  CHECK(lans::channel_index("2", names) == 2);
  CHECK(lans::channel_index("3", names) == -1);
  CHECK(lans::channel_index("", names) == -1);
  CHECK(lans::channel_index("1x", names) == -1);
  CHECK(lans::channel_index("-1", names) == -1);
  CHECK(lans::channel_index("Body", names) == -1);
  CHECK(lans::channel_index("99999999999999999999999", names) == -1);
}

TEST_CASE("joined_names lists the channels for error messages") {
  CHECK(lans::joined_names(std::vector<std::string>{"a", "b", "c"}) == "a, b, c");
  CHECK(lans::joined_names(std::vector<std::string>{"only"}) == "only");
  CHECK(lans::joined_names(std::vector<std::string>{}).empty());
}
