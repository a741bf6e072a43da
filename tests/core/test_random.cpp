#include "lans/core/random.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

TEST_CASE("rng: same seed same numbers, streams differ, state round-trips") {
  lans::rng a(42), b(42), c(42, 1), d(43);
  for (int i = 0; i < 100; ++i) {
    const auto x = a();
    CHECK(x == b());
    CHECK(x != c());
    CHECK(x != d());
  }
  const auto saved = a.state();
  std::vector<std::uint64_t> first;
  for (int i = 0; i < 10; ++i) first.push_back(a());
  a.set_state(saved);
  for (int i = 0; i < 10; ++i) CHECK(a() == first[static_cast<std::size_t>(i)]);
}

TEST_CASE("rng: known first outputs (portability of the stream)") {
  // Pinned so that a change of the generator or its seeding, which would silently change every
  // experiment's numbers, fails here. The values were produced by this implementation once.
  lans::rng g(0);
  CHECK(g() == 413363158438381972ULL);
  CHECK(g() == 15628700375737320210ULL);
  lans::rng h(42, 7);
  CHECK(h() == 10491148682502078195ULL);
  CHECK(lans::random::uniform01(h) == 0.89757297730299912);
}

TEST_CASE("uniform01 and normal: moments within 5 standard errors") {
  lans::rng g(7);
  const int n = 400000;
  double s = 0, s2 = 0, z = 0, z2 = 0, z4 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = lans::random::uniform01(g);
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    s += u;
    s2 += u * u;
    const double v = lans::random::normal<double>(g);
    z += v;
    z2 += v * v;
    z4 += v * v * v * v;
  }
  CHECK(std::abs(s / n - 0.5) < 5 * std::sqrt(1.0 / 12 / n));
  CHECK(std::abs(s2 / n - 1.0 / 3) < 5 * std::sqrt((1.0 / 5 - 1.0 / 9) / n));
  CHECK(std::abs(z / n) < 5 * std::sqrt(1.0 / n));
  CHECK(std::abs(z2 / n - 1.0) < 5 * std::sqrt(2.0 / n));
  CHECK(std::abs(z4 / n - 3.0) < 5 * std::sqrt(96.0 / n));
}

TEST_CASE_TEMPLATE("normal is normal_from_uniforms of the two uniforms it draws, in that order", T, float,
                   double) {
  lans::rng g(11), h(11);
  for (int i = 0; i < 1000; ++i) {
    const T z = lans::random::normal<T>(g);
    const double u1 = lans::random::uniform01_open_left(h);
    const double u2 = lans::random::uniform01(h);
    REQUIRE(z == lans::random::normal_from_uniforms<T>(u1, u2));
  }
  CHECK(g() == h());
  // The order matters: swapped, the same two uniforms give another number.
  lans::rng a(3), b(3);
  const double u1 = lans::random::uniform01_open_left(b), u2 = lans::random::uniform01(b);
  CHECK(lans::random::normal<T>(a) != lans::random::normal_from_uniforms<T>(u2, u1));
}

TEST_CASE("uniform_index: in range and uniform") {
  lans::rng g(3);
  const int n = 7, draws = 70000;
  std::vector<int> counts(n, 0);
  for (int i = 0; i < draws; ++i) {
    const auto k = lans::random::uniform_index(g, n);
    REQUIRE(k < static_cast<std::uint64_t>(n));
    counts[k]++;
  }
  const double p = 1.0 / n, sd = std::sqrt(draws * p * (1 - p));
  for (int c : counts) CHECK(std::abs(c - draws * p) < 5 * sd);
}

TEST_CASE_TEMPLATE("uniform: bounds for float and double", T, float, double) {
  lans::rng g(1);
  for (int i = 0; i < 1000; ++i) {
    const T x = lans::random::uniform<T>(g, T(-2), T(3));
    CHECK(x >= T(-2));
    CHECK(x <= T(3));
  }
}
