/// @file archive_concepts.hpp
/// @brief What the archives of core/archive.hpp are, what a record sink is, and how an enum declares
/// the values a read may accept.
#pragma once

#include <array>
#include <concepts>
#include <cstdint>
#include <string>
#include <type_traits>

#include "lans/core/record_io.hpp"

namespace lans {

/// @brief An archive: `ar(values...)` writes the values (`A::is_reading` false) or fills them (true);
/// the same `serialize(ar)` of a type runs in both directions.
template <class A>
concept Archive = requires(A& a, int& i) {
  { A::is_reading } -> std::convertible_to<bool>;
  a(i);
};

/// @brief The range of an enum an archive accepts on read: specialise with `static constexpr E min, max`
/// (inclusive; values between them must all be valid). An enum without it cannot be archived.
template <class E>
struct archive_enum;

/// @brief An enum that declares its valid range through `archive_enum`.
template <class E>
concept ArchivableEnum = std::is_enum_v<E> && requires {
  { archive_enum<E>::min } -> std::convertible_to<E>;
  { archive_enum<E>::max } -> std::convertible_to<E>;
};

/// @brief Where a file's records go: `sink(tag, version, value)` writes (or counts) one record whose
/// payload is `value`'s archive and returns its checksum (0 when only counting);
/// `sink.file_header(magic, version)` writes a file's 8-byte magic and its version; `sink.bytes()` is
/// the total so far.
template <class S>
concept RecordSink = requires(S& s, const record_tag& t, std::uint32_t v, const std::array<char, 8>& m) {
  { s(t, v, 0) } -> std::same_as<std::uint64_t>;
  s.file_header(m, v);
  { s.bytes() } -> std::same_as<std::uint64_t>;
};

}  // namespace lans
