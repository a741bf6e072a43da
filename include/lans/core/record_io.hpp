/// @file record_io.hpp
/// @brief Framed, versioned, checksummed records in a binary stream: the one framing of every lans
/// checkpoint (durable atomic file writes: core/file_system.hpp).
///
/// A record is
///
///     char[4]  tag (e.g. "AGNT")
///     u32      record version
///     u64      payload size n
///     u8[n]    payload
///     u64      XXH64 of the payload (core/checksum.hpp)
///
/// in x86-64 byte order. Readers verify the tag, version, size and checksum before they hand out a
/// payload, and can skip a record without reading it. What a payload holds is written and read by the
/// archives of core/archive.hpp, from one `serialize` per type.
#pragma once

#include <algorithm>
#include <array>
#include <concepts>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "lans/core/checksum.hpp"
#include "lans/core/file_system.hpp"

namespace lans {

/// @brief A file or record that cannot be read as written: truncated, corrupt, of another version or
/// of the wrong kind; what() names the file or record and what is wrong.
///
/// The file, when the thrower knows it, is a field (`file()`), so that code that adds the file to an
/// error from below asks the error rather than searching its text.
class record_error : public std::runtime_error {
 public:
  /// @brief An error of a record or stream whose file the thrower does not know.
  explicit record_error(const std::string& what) : std::runtime_error(what) {}
  /// @brief An error of `file`: what() is "<file>: <what>".
  record_error(const std::filesystem::path& file, const std::string& what)
      : std::runtime_error(file.string() + ": " + what), file_(file) {}
  /// @brief The file the error names, or empty when it names none.
  [[nodiscard]] const std::filesystem::path& file() const noexcept { return file_; }

 private:
  std::filesystem::path file_;
};

/// @brief A record's four-character tag.
using record_tag = std::array<char, 4>;

/// @brief The tag spelled by a 4-character literal, e.g. `make_tag("AGNT")`.
[[nodiscard]] constexpr record_tag make_tag(const char (&s)[5]) { return {s[0], s[1], s[2], s[3]}; }

/// @brief Printable form of a tag.
[[nodiscard]] inline std::string tag_string(const record_tag& t) { return std::string(t.data(), t.size()); }

/// @brief Bytes of a record's header (tag, version, payload size).
inline constexpr std::uint64_t record_header_bytes =
    sizeof(record_tag) + sizeof(std::uint32_t) + sizeof(std::uint64_t);
/// @brief Bytes of a record's trailing checksum.
inline constexpr std::uint64_t record_checksum_bytes = sizeof(std::uint64_t);
/// @brief Bytes of a whole record of `payload` payload bytes, with its header and checksum.
[[nodiscard]] constexpr std::uint64_t record_bytes(std::uint64_t payload) noexcept {
  return record_header_bytes + payload + record_checksum_bytes;
}

namespace detail {
// "<where>: " before a message, or nothing when the caller names the place itself (e.g. by the file,
// added as record_error::file()).
[[nodiscard]] inline std::string at_where(std::string_view where) {
  return where.empty() ? std::string() : std::string(where) + ": ";
}
}  // namespace detail

/// @brief Writes one record whose payload of exactly `size` bytes is streamed in pieces by `add`, so
/// that a large payload (a replay segment) is never assembled in memory; `finish` checks the size and
/// appends the checksum.
class record_writer {
 public:
  /// @brief Writes the header of a record of `size` payload bytes to `os`.
  record_writer(std::ostream& os, const record_tag& tag, std::uint32_t version, std::uint64_t size)
      : os_(os), tag_(tag), size_(size) {
    os_.write(tag.data(), 4);
    os_.write(reinterpret_cast<const char*>(&version), sizeof version);
    os_.write(reinterpret_cast<const char*>(&size), sizeof size);
  }
  /// @brief Appends `n` payload bytes.
  void add(const void* data, std::size_t n) {
    if (n > size_ - done_) fail("more payload than the announced " + std::to_string(size_) + " bytes");
    sum_.add(data, n);
    os_.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
    done_ += n;
  }
  /// @brief Appends the bytes of a trivially copyable value.
  template <class V>
  requires std::is_trivially_copyable_v<V>
  void add_value(const V& v) { add(&v, sizeof v); }
  /// @brief Appends the checksum; throws `record_error` if the payload is short or the stream failed.
  void finish() {
    if (done_ != size_)
      fail(std::to_string(done_) + " payload bytes written, " + std::to_string(size_) + " announced");
    const std::uint64_t h = sum_.value();
    os_.write(reinterpret_cast<const char*>(&h), sizeof h);
    if (!os_) fail("the output stream failed");
  }
  /// @brief The checksum written by finish().
  [[nodiscard]] std::uint64_t checksum() const noexcept { return sum_.value(); }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw record_error("lans::record_writer: record " + tag_string(tag_) + ": " + what);
  }
  std::ostream& os_;
  record_tag tag_;
  std::uint64_t size_, done_ = 0;
  detail::checksum64 sum_;
};

/// @brief Writes one record with `payload`.
inline void write_record(std::ostream& os, const record_tag& tag, std::uint32_t version,
                         std::string_view payload) {
  record_writer w(os, tag, version, payload.size());
  w.add(payload.data(), payload.size());
  w.finish();
}

/// @brief The payload of the END record that closes a lans file: no fields, so that its archive is
/// empty (core/archive.hpp).
struct end_record {
  /// @brief Its fields: none.
  template <class Ar>
  void serialize(Ar&) {}
};

/// @brief The header of a record, read by `read_record_header`.
struct record_header {
  record_tag tag{};           ///< the record's tag
  std::uint32_t version = 0;  ///< its version
  std::uint64_t size = 0;     ///< payload bytes
};

/// @brief Reads the next record's header; throws `record_error` naming `where` on a short read.
inline record_header read_record_header(std::istream& is, std::string_view where) {
  record_header h;
  is.read(h.tag.data(), 4);
  is.read(reinterpret_cast<char*>(&h.version), sizeof h.version);
  is.read(reinterpret_cast<char*>(&h.size), sizeof h.size);
  if (!is) throw record_error(detail::at_where(where) + "truncated: the stream ends inside a record header");
  return h;
}

/// @brief Reads the payload of a record whose header was just read, verifying its checksum and
/// `max_size`; throws `record_error` naming `where` and the record.
/// If `sum` is given it receives the (verified) checksum.
inline std::string read_record_payload(std::istream& is, const record_header& h, std::string_view where,
                                       std::uint64_t max_size = std::uint64_t{1} << 40,
                                       std::uint64_t* sum_out = nullptr) {
  const std::string what = detail::at_where(where) + "record " + tag_string(h.tag);
  if (h.size > max_size) {
    throw record_error(what + " announces " + std::to_string(h.size) + " bytes, more than the " +
                       std::to_string(max_size) + " it may hold (corrupt header)");
  }
  std::string payload;
  // Grown as it arrives, so a corrupt size cannot make us allocate what the stream does not hold.
  constexpr std::uint64_t chunk = std::uint64_t{1} << 24;
  for (std::uint64_t done = 0; done < h.size;) {
    const std::uint64_t k = std::min(chunk, h.size - done);
    payload.resize(static_cast<std::size_t>(done + k));
    is.read(payload.data() + done, static_cast<std::streamsize>(k));
    if (static_cast<std::uint64_t>(is.gcount()) != k) {
      throw record_error(what +
                         " is truncated: " + std::to_string(done + static_cast<std::uint64_t>(is.gcount())) +
                         " of " + std::to_string(h.size) + " payload bytes");
    }
    done += k;
  }
  std::uint64_t stored = 0;
  is.read(reinterpret_cast<char*>(&stored), sizeof stored);
  if (!is) throw record_error(what + " is truncated: its checksum is missing");
  detail::checksum64 sum;
  sum.add(payload);
  if (sum.value() != stored) throw record_error(what + ": checksum mismatch (the data is corrupt)");
  if (sum_out != nullptr) *sum_out = stored;
  return payload;
}

/// @brief Reads the next record, which must carry `tag` and `version`; returns its verified payload
/// (and its checksum in `sum`, if given).
inline std::string read_record(std::istream& is, const record_tag& tag, std::uint32_t version,
                               std::string_view where, std::uint64_t* sum = nullptr) {
  const record_header h = read_record_header(is, where);
  if (h.tag != tag) {
    throw record_error(detail::at_where(where) + "expected record " + tag_string(tag) + ", found " +
                       tag_string(h.tag) + " (not a lans file of this kind, or corrupt)");
  }
  if (h.version != version) {
    throw record_error(detail::at_where(where) + "record " + tag_string(tag) + " has version " +
                       std::to_string(h.version) + "; this build reads version " + std::to_string(version));
  }
  return read_record_payload(is, h, where, std::uint64_t{1} << 40, sum);
}

/// @brief Skips the payload of a record whose header was just read (unverified) and returns its
/// stored checksum.
inline std::uint64_t skip_record(std::istream& is, const record_header& h, std::string_view where) {
  // A corrupt size beyond any real record would wrap the signed seek offset.
  if (h.size > (std::uint64_t{1} << 40))
    throw record_error(detail::at_where(where) + "record " + tag_string(h.tag) + " announces " +
                       std::to_string(h.size) + " bytes (corrupt header)");
  is.seekg(static_cast<std::streamoff>(h.size), std::ios::cur);
  std::uint64_t stored = 0;
  is.read(reinterpret_cast<char*>(&stored), sizeof stored);
  if (!is) throw record_error(detail::at_where(where) + "truncated inside record " + tag_string(h.tag));
  return stored;
}

/// @brief The 8-byte magic of a lans file, then its u32 version: what a `RecordSink`'s `file_header`
/// writes.
using file_magic = std::array<char, 8>;

/// @brief Reads and checks the magic and version at the start of `is` (a `kind` such as "checkpoint
/// state"), leaving the stream just past them; throws `record_error` (naming no file: the caller adds
/// it) when the file is shorter, of another kind, or of another version, saying which.
inline void check_file_header(std::istream& is, const file_magic& magic, std::uint32_t version,
                              std::string_view kind) {
  file_magic m{};
  std::uint32_t v = 0;
  is.read(m.data(), m.size());
  is.read(reinterpret_cast<char*>(&v), sizeof v);
  if (!is) throw record_error("truncated (shorter than its header)");
  if (m != magic) throw record_error("bad magic: not a lans " + std::string(kind));
  if (v != version) {
    throw record_error("a version-" + std::to_string(v) + " " + std::string(kind) + " of " +
                       (v < version ? "an earlier" : "a later") + " lans; this build reads version " +
                       std::to_string(version) +
                       ": retrain, or resume it with the lans version that wrote it");
  }
}

}  // namespace lans
