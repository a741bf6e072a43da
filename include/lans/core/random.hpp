/// @file random.hpp
/// @brief Portable, checkpointable random numbers: xoshiro256++ and the few distributions lans uses.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>

namespace lans {

/// @brief xoshiro256++ (Blackman & Vigna), a small-state generator whose state can be checkpointed.
///
/// The standard library's distributions are implementation-defined, so lans draws through the
/// functions below instead; with them the same seed gives the same numbers on every platform.
class rng {
 public:
  using result_type = std::uint64_t;
  using state_type = std::array<std::uint64_t, 4>;

  /// @brief Seeds from one 64-bit value and an optional stream id (independent streams per role).
  explicit rng(std::uint64_t seed = 0, std::uint64_t stream = 0) noexcept { this->seed(seed, stream); }

  /// @brief Re-seeds; splitmix64 expands the seed so nearby seeds give unrelated streams.
  void seed(std::uint64_t seed, std::uint64_t stream = 0) noexcept {
    std::uint64_t x = seed ^ (stream * 0xD1B54A32D192ED03ULL + 0x8BB84B93962EACC9ULL);
    for (auto& s : s_) s = splitmix64(x);
  }

  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return std::numeric_limits<result_type>::max(); }

  result_type operator()() noexcept {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// @brief The full generator state, for checkpoints.
  [[nodiscard]] const state_type& state() const noexcept { return s_; }
  /// @brief Restores a state obtained from state().
  void set_state(const state_type& s) noexcept { s_ = s; }

  friend bool operator==(const rng&, const rng&) = default;

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  static constexpr std::uint64_t splitmix64(std::uint64_t& x) noexcept {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  state_type s_{};
};

static_assert(std::uniform_random_bit_generator<rng>);

namespace random {

/// @brief Uniform double in [0, 1) from the top 53 bits of one draw.
template <std::uniform_random_bit_generator G>
[[nodiscard]] double uniform01(G& g) {
  static_assert(
      G::max() == std::numeric_limits<std::uint64_t>::max() && G::min() == 0,
      "lans::random needs a generator producing full 64-bit words (e.g. lans::rng, std::mt19937_64)");
  return static_cast<double>(g() >> 11) * 0x1.0p-53;
}

/// @brief Uniform double in (0, 1]: safe as the argument of a logarithm.
template <std::uniform_random_bit_generator G>
[[nodiscard]] double uniform01_open_left(G& g) {
  return 1.0 - uniform01(g);
}

/// @brief Uniform value in [lo, hi).
template <class T, std::uniform_random_bit_generator G>
[[nodiscard]] T uniform(G& g, T lo, T hi) {
  return static_cast<T>(static_cast<double>(lo) +
                        (static_cast<double>(hi) - static_cast<double>(lo)) * uniform01(g));
}

/// @brief True with probability p.
template <std::uniform_random_bit_generator G>
[[nodiscard]] bool bernoulli(G& g, double p) {
  return uniform01(g) < p;
}

/// @brief Uniform integer in [0, n), n > 0, without modulo bias (Lemire's multiply-shift).
template <std::uniform_random_bit_generator G>
[[nodiscard]] std::uint64_t uniform_index(G& g, std::uint64_t n) {
  std::uint64_t x = g();
  __uint128_t m = static_cast<__uint128_t>(x) * n;
  auto low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      x = g();
      m = static_cast<__uint128_t>(x) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

/// @brief Box-Muller's standard normal from its two uniforms: u1 in (0, 1] (uniform01_open_left), u2 in
/// [0, 1) (uniform01), drawn in that order.
template <class T = double>
[[nodiscard]] T normal_from_uniforms(double u1, double u2) {
  return static_cast<T>(std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2));
}

/// @brief Standard normal draw by Box-Muller; uses two uniforms, keeps no cached state.
template <class T = double, std::uniform_random_bit_generator G>
[[nodiscard]] T normal(G& g) {
  const double u1 = uniform01_open_left(g);
  const double u2 = uniform01(g);
  return normal_from_uniforms<T>(u1, u2);
}

}  // namespace random
}  // namespace lans
