/// @file checksum.hpp
/// @brief The one checksum of every lans file record (FNV-1a, 64 bit).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace lans::detail {

/// FNV-1a over bytes, fed incrementally; detects the truncations and bit flips a checkpoint suffers.
struct fnv1a {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void add(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 0x100000001b3ULL;
    }
  }
  void add(std::string_view s) { add(s.data(), s.size()); }
};

}  // namespace lans::detail
