// The critic-memory setting: its names, how configuration text parses into it, and the error for a name
// it does not know.
#include "lans/sac/critic_memory.hpp"

#include <doctest/doctest.h>

#include <sstream>
#include <stdexcept>
#include <string_view>

using lans::sac::critic_memory_mode;

static_assert(lans::sac::to_string(critic_memory_mode::replayed) == "replayed");
static_assert(lans::sac::to_string(critic_memory_mode::sampled) == "sampled");

TEST_CASE("critic_memory names round-trip through the parser and the stream") {
  for (const auto m : {critic_memory_mode::replayed, critic_memory_mode::sampled}) {
    CHECK(lans::sac::parse_critic_memory(lans::sac::to_string(m)) == m);
    std::ostringstream os;
    os << m;
    CHECK(os.str() == lans::sac::to_string(m));
    critic_memory_mode parsed =
        m == critic_memory_mode::sampled ? critic_memory_mode::replayed : critic_memory_mode::sampled;
    lans::sac::parse_config_value(os.str(), parsed);
    CHECK(parsed == m);
  }
  // Every name the schema lists parses.
  const std::string_view choices = lans::sac::config_choices(critic_memory_mode{});
  CHECK(choices == "replayed, sampled");
}

TEST_CASE("critic_memory parsing ignores surrounding blanks and a CR, nothing else") {
  CHECK(lans::sac::parse_critic_memory("  sampled\t") == critic_memory_mode::sampled);
  CHECK(lans::sac::parse_critic_memory("\treplayed\r") == critic_memory_mode::replayed);
  CHECK_THROWS_WITH_AS(lans::sac::parse_critic_memory("Sampled"),
                       "lans::sac::parse_critic_memory: critic_memory = \"Sampled\" is unknown; known: "
                       "replayed, sampled",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::sac::parse_critic_memory("re played"),
                       doctest::Contains("\"re played\" is unknown"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::sac::parse_critic_memory("   "),
                       doctest::Contains("critic_memory = \"\" is unknown"), std::invalid_argument);
}
