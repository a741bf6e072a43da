#include "lans/core/checksum.hpp"

#include <doctest/doctest.h>

#include <string>

TEST_CASE("fnv1a: the published FNV-1a 64 values, fed at once or in pieces") {
  lans::detail::fnv1a empty;
  CHECK(empty.h == 0xcbf29ce484222325ULL);
  lans::detail::fnv1a a;
  a.add(std::string_view("a"));
  CHECK(a.h == 0xaf63dc4c8601ec8cULL);
  lans::detail::fnv1a whole, parts;
  whole.add(std::string_view("foobar"));
  parts.add(std::string_view("foo"));
  parts.add(std::string_view("bar"));
  CHECK(whole.h == 0x85944171f73967e8ULL);
  CHECK(parts.h == whole.h);
}
