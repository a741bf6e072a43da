/// @file checksum.hpp
/// @brief The one checksum of every lans file record: XXH64 (seed 0), fed incrementally.
///
/// XXH64 reads eight bytes per multiply on four independent lanes, so it checks a checkpoint at memory
/// speed; a byte-at-a-time hash such as FNV-1a would be the slowest part of writing one.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace lans::detail {

/// @brief XXH64 over bytes, fed in pieces of any size; `value()` equals the one-shot XXH64 of the
/// concatenation (tests/core/test_checksum.cpp pins the reference values).
class checksum64 {
 public:
  /// @brief Adds `n` bytes at `data`.
  void add(const void* data, std::size_t n) {
    if (n == 0) return;  // data may then be null, which memcpy must not see
    const auto* p = static_cast<const unsigned char*>(data);
    total_ += n;
    if (buffered_ > 0) {
      const std::size_t k = std::min(n, std::size_t{32} - buffered_);
      std::memcpy(buf_ + buffered_, p, k);
      buffered_ += k;
      p += k;
      n -= k;
      if (buffered_ < 32) return;
      stripe(buf_);
      buffered_ = 0;
    }
    for (; n >= 32; p += 32, n -= 32) stripe(p);
    if (n > 0) std::memcpy(buf_, p, n);
    buffered_ = n;
  }
  /// @brief Adds the bytes of `s`.
  void add(std::string_view s) { add(s.data(), s.size()); }

  /// @brief The hash of everything added so far (the state is unchanged: more may be added).
  [[nodiscard]] std::uint64_t value() const noexcept {
    std::uint64_t h = 0;
    if (total_ >= 32) {
      h = rotl(v_[0], 1) + rotl(v_[1], 7) + rotl(v_[2], 12) + rotl(v_[3], 18);
      for (const std::uint64_t v : v_) h = (h ^ round(0, v)) * p1 + p4;
    } else {
      h = p5;
    }
    h += total_;
    const unsigned char* p = buf_;
    std::size_t n = buffered_;
    for (; n >= 8; p += 8, n -= 8) h = rotl(h ^ round(0, load64(p)), 27) * p1 + p4;
    if (n >= 4) {
      h = rotl(h ^ (static_cast<std::uint64_t>(load32(p)) * p1), 23) * p2 + p3;
      p += 4;
      n -= 4;
    }
    for (; n > 0; ++p, --n) h = rotl(h ^ (*p * p5), 11) * p1;
    h ^= h >> 33;
    h *= p2;
    h ^= h >> 29;
    h *= p3;
    h ^= h >> 32;
    return h;
  }

  /// @brief The XXH64 of `n` bytes at `data`, at once.
  [[nodiscard]] static std::uint64_t of(const void* data, std::size_t n) {
    checksum64 c;
    c.add(data, n);
    return c.value();
  }

 private:
  static constexpr std::uint64_t p1 = 0x9E3779B185EBCA87ULL, p2 = 0xC2B2AE3D27D4EB4FULL,
                                 p3 = 0x165667B19E3779F9ULL, p4 = 0x85EBCA77C2B2AE63ULL,
                                 p5 = 0x27D4EB2F165667C5ULL;
  static constexpr std::uint64_t rotl(std::uint64_t x, int r) noexcept { return (x << r) | (x >> (64 - r)); }
  static constexpr std::uint64_t round(std::uint64_t acc, std::uint64_t in) noexcept {
    return rotl(acc + in * p2, 31) * p1;
  }
  // Little-endian loads: lans files are in x86-64 byte order (core/record_io.hpp).
  static std::uint64_t load64(const unsigned char* p) noexcept {
    std::uint64_t v;
    std::memcpy(&v, p, 8);
    return v;
  }
  static std::uint32_t load32(const unsigned char* p) noexcept {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
  }
  void stripe(const unsigned char* p) noexcept {
    for (int i = 0; i < 4; ++i) v_[i] = round(v_[i], load64(p + 8 * i));
  }

  std::uint64_t v_[4] = {p1 + p2, p2, 0, 0 - p1};
  unsigned char buf_[32] = {};
  std::size_t buffered_ = 0;
  std::uint64_t total_ = 0;
};

}  // namespace lans::detail
