#include "lans/core/config.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <tuple>

namespace {
enum class shade { light, dark };
[[maybe_unused]] void parse_config_value(std::string_view text, shade& out) {
  if (text == "light") {
    out = shade::light;
  } else if (text == "dark") {
    out = shade::dark;
  } else {
    throw std::invalid_argument("shade = \"" + std::string(text) + "\" is unknown; known: light, dark");
  }
}
[[maybe_unused]] std::string_view to_string(shade s) { return s == shade::light ? "light" : "dark"; }
[[maybe_unused]] constexpr std::string_view config_choices(shade) { return "light, dark"; }

struct spec {
  static constexpr double rate = 0.5;
  static constexpr int count = 3;
};
struct bad_spec : spec {
  static constexpr int count = 0;
};

struct demo {
  double rate = 0.1;
  int count = 1;
  std::int64_t big = 7;
  std::string label = "x";
  bool flag = false;
  shade tone = shade::light;
  static constexpr std::string_view where = "demo";
  static constexpr std::string_view key_kind = "setting";
  static constexpr auto fields() {
    using b = lans::bound_kind;
    return std::tuple{
        lans::field(
            "rate", &demo::rate, [](auto s) { return decltype(s)::type::rate; }, "a rate", 0, b::open, 1,
            b::closed),
        lans::field(
            "count", &demo::count, [](auto s) { return decltype(s)::type::count; }, "a count", 1, b::closed),
        lans::field(
            "big", &demo::big, [](auto) { return std::int64_t{7}; }, "a large count", 0, b::closed),
        lans::field(
            "label", &demo::label, [](auto) { return std::string("x"); }, "a name"),
        lans::field(
            "flag", &demo::flag, [](auto) { return false; }, "a switch"),
        lans::field(
            "tone", &demo::tone, [](auto) { return shade::light; }, "an enumeration"),
    };
  }
  static constexpr std::string_view choices(std::string_view key) {
    return key == "label" ? "x, \"quoted\"" : std::string_view{};
  }
  void validate_relations() const {
    if (big < count) throw std::invalid_argument("demo: big must be at least count");
  }
};
using table = lans::config_table<demo>;
}  // namespace

static_assert(table::spec_in_range<spec>());
static_assert(!table::spec_in_range<bad_spec>());
static_assert(table::first_spec_out_of_range<bad_spec>() == "count");

TEST_CASE("config_table: from a spec, set by name, printed and parsed back") {
  demo d = table::from_spec<spec>();
  CHECK(d.rate == 0.5);
  CHECK(d.count == 3);
  table::set(d, "rate", " 0.25\r");
  table::set(d, "big", "9000000000");
  table::set(d, "label", "hello world");
  table::set(d, "flag", "true");
  table::set(d, "tone", "dark");
  CHECK(d.rate == 0.25);
  CHECK(d.big == 9000000000);
  CHECK(d.label == "hello world");
  CHECK(d.flag);
  CHECK(d.tone == shade::dark);
  const std::string text = table::to_string(d);
  CHECK(text == "rate = 0.25\ncount = 3\nbig = 9000000000\nlabel = hello world\nflag = true\ntone = dark\n");
  demo back;
  for (const auto& e : lans::parse_key_values(text, "text")) table::set(back, e.key, e.value);
  CHECK(table::to_string(back) == text);
  CHECK(table::describe().find("rate: a rate (must lie in (0, 1])") != std::string::npos);
}

TEST_CASE("config_table: bad keys and values are errors naming them, and leave the config unchanged") {
  demo d;
  const std::string before = table::to_string(d);
  CHECK_THROWS_WITH_AS(table::set(d, "rte", "1"),
                       "demo: unknown setting \"rte\"; known: rate, count, big, label, flag, tone",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(table::set(d, "rate", "0"), "demo: rate = 0 must lie in (0, 1]",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(table::set(d, "rate", "inf"), doctest::Contains("rate = inf"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(table::set(d, "count", "2.5"), "demo: count = \"2.5\" is not a valid integer",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(table::set(d, "count", ""), doctest::Contains("is not a valid integer"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(table::set(d, "count", "0"), "demo: count = 0 must be at least 1",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(table::set(d, "flag", "maybe"), doctest::Contains("not a valid boolean"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(table::set(d, "tone", "grey"), doctest::Contains("shade = \"grey\" is unknown"),
                       std::invalid_argument);
  CHECK(table::to_string(d) == before);
  // A constraint between fields is validate's, once every field is set: set takes a value that
  // breaks it for now (another set may repair it), validate refuses it.
  auto e = d;
  table::set(e, "count", "8");
  CHECK(e.count == 8);
  CHECK_THROWS_WITH_AS(table::validate(e), "demo: big must be at least count", std::invalid_argument);
  table::set(e, "big", "8");
  CHECK_NOTHROW(table::validate(e));
}

TEST_CASE("parse_key_values: comments, blanks and line numbers") {
  const auto e = lans::parse_key_values("# header\n a = 1 \n\nb=two # note\n", "f.cfg");
  REQUIRE(e.size() == 2);
  CHECK(e[0].key == "a");
  CHECK(e[0].value == "1");
  CHECK(e[0].line == 2);
  CHECK(e[1].key == "b");
  CHECK(e[1].value == "two");
  CHECK(e[1].line == 4);
  CHECK_THROWS_WITH_AS(lans::parse_key_values("a = 1\nnonsense\n", "f.cfg"),
                       "f.cfg:2: expected key = value, got \"nonsense\"", std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::parse_key_values(" = 3", "f.cfg"), "f.cfg:1: the key before '=' is empty",
                       std::invalid_argument);
}

TEST_CASE("config_table: the schema lists every field with its type, default, range, choices and help") {
  demo d;
  d.rate = 0.25;
  const std::string json = lans::config_table<demo>::schema(d);
  CHECK(json ==
        "[\n"
        " {\"key\": \"rate\", \"type\": \"number\", \"default\": 0.25, \"min\": 0, \"min_inclusive\": false, "
        "\"max\": 1, \"max_inclusive\": true, \"choices\": null, \"help\": \"a rate\"},\n"
        " {\"key\": \"count\", \"type\": \"integer\", \"default\": 1, \"min\": 1, \"min_inclusive\": true, "
        "\"max\": null, \"max_inclusive\": false, \"choices\": null, \"help\": \"a count\"},\n"
        " {\"key\": \"big\", \"type\": \"integer\", \"default\": 7, \"min\": 0, \"min_inclusive\": true, "
        "\"max\": null, \"max_inclusive\": false, \"choices\": null, \"help\": \"a large count\"},\n"
        " {\"key\": \"label\", \"type\": \"string\", \"default\": \"x\", \"min\": null, \"min_inclusive\": "
        "false, "
        "\"max\": null, \"max_inclusive\": false, \"choices\": [\"x\", \"\\\"quoted\\\"\"], \"help\": \"a "
        "name\"},\n"
        " {\"key\": \"flag\", \"type\": \"boolean\", \"default\": false, \"min\": null, \"min_inclusive\": "
        "false, "
        "\"max\": null, \"max_inclusive\": false, \"choices\": null, \"help\": \"a switch\"},\n"
        " {\"key\": \"tone\", \"type\": \"choice\", \"default\": \"light\", \"min\": null, "
        "\"min_inclusive\": false, "
        "\"max\": null, \"max_inclusive\": false, \"choices\": [\"light\", \"dark\"], \"help\": \"an "
        "enumeration\"}\n"
        "]");
  CHECK(lans::json_string("a\tb\\c") == "\"a\\u0009b\\\\c\"");
}
