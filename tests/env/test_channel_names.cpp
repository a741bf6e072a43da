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

// The name of a channel is resolved at compile time where it is a constant.
static_assert(lans::channel_of<named_point_mass<double>>("goal") == 1);
static_assert(lans::channel_of<named_point_mass<double>>("0") == 0, "an index works as well as a name");
static_assert(lans::channel_of<lans::point_mass<float>>("1") == 1, "an unnamed task's channels by index");

TEST_CASE_TEMPLATE("channel_of: a task's channel by name or index, unknown names refused naming them", T,
                   float, double) {
  std::string body = "body";  // not a constant: the run-time path
  CHECK(lans::channel_of<named_point_mass<T>>(body) == 0);
  CHECK(lans::channel_of<named_point_mass<T>>(std::string("goal")) == 1);
  CHECK(lans::channel_of<lans::point_mass<T>>(std::string("0")) == 0);
  CHECK_THROWS_WITH_AS(
      (void)lans::channel_of<named_point_mass<T>>(std::string("Body")),
      "lans::channel_of: no channel \"Body\"; the channels are body, goal (or an index below 2)",
      std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)lans::channel_of<lans::point_mass<T>>(std::string("2")),
                       "lans::channel_of: no channel \"2\"; the channels are 0, 1 (or an index below 2)",
                       std::invalid_argument);
  for (const char* bad : {"", "-1", "1x", "9999999999"})
    CHECK_THROWS_AS((void)lans::channel_of<named_point_mass<T>>(std::string(bad)), std::invalid_argument);
}

TEST_CASE("channel_of: an AMDP's channels are its environment's") {
  struct amdp_like {
    using env_type = named_point_mass<double>;
  };
  CHECK(lans::channel_of<amdp_like>(std::string("goal")) == 1);
}
