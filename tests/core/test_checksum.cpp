#include "lans/core/checksum.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <string>

namespace {
std::uint64_t once(const std::string& s) { return lans::detail::checksum64::of(s.data(), s.size()); }

// 771 bytes: every tail length (8-, 4- and 1-byte steps) after many full 32-byte stripes.
std::string long_input() {
  std::string s;
  for (int r = 0; r < 3; ++r)
    for (int i = 0; i < 256; ++i) s.push_back(static_cast<char>(i));
  return s + "xyz";
}
}  // namespace

TEST_CASE("checksum64: the reference XXH64 values (libxxhash 0.8.1, seed 0)") {
  CHECK(once("") == 0xef46db3751d8e999ULL);
  CHECK(once("a") == 0xd24ec4f1a98c6e5bULL);
  CHECK(once("abc") == 0x44bc2cf5ad770999ULL);
  CHECK(once("0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ") == 0x7639d419de614eedULL);
  CHECK(once(long_input()) == 0xe921a1b45bd779f8ULL);
}

TEST_CASE("checksum64: fed in pieces of every size, the value is that of the whole") {
  const std::string s = long_input();
  for (std::size_t piece : {1, 3, 7, 8, 31, 32, 33, 100}) {
    CAPTURE(piece);
    lans::detail::checksum64 c;
    for (std::size_t at = 0; at < s.size(); at += piece) c.add(s.data() + at, std::min(piece, s.size() - at));
    CHECK(c.value() == 0xe921a1b45bd779f8ULL);
  }
  // value() does not consume the state.
  lans::detail::checksum64 c;
  c.add(std::string_view("ab"));
  (void)c.value();
  c.add(std::string_view("c"));
  CHECK(c.value() == 0x44bc2cf5ad770999ULL);
}

TEST_CASE("checksum64: one flipped bit anywhere changes the value") {
  const std::string s = long_input();
  const std::uint64_t ref = once(s);
  for (std::size_t i = 0; i < s.size(); i += 37) {
    std::string t = s;
    t[i] = static_cast<char>(t[i] ^ 0x04);
    CHECK(once(t) != ref);
  }
}
