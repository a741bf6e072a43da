/// @file archive.hpp
/// @brief One `serialize(Archive&)` per type, run by a writing, a counting and a reading archive over
/// the records of core/record_io.hpp, so that what is written and what is read cannot drift apart
/// (cereal's design, without the dependency: the library keeps Eigen as its only one).
///
/// A type provides
///
///     template <class Archive> void serialize(Archive& ar) { ar(field("a", a_), field("b", b_)); }
///
/// or a free `serialize(Archive&, T&)` found by argument-dependent lookup. `output_archive` emits the
/// fields, `size_archive` counts their bytes (a record's size before it is streamed), `input_archive`
/// fills them from a verified payload and checks every read: a truncated payload, a wrong shape, a short
/// string, a bool or enum value out of range, a wrong count, or bytes left over throw `record_error`
/// naming the record and the field. A reading-only check (`if constexpr (Archive::is_reading)`) may
/// follow a field; the fields themselves are the same in both directions.
///
/// Encoding, in x86-64 byte order: arithmetic values at their own width; bool as one byte, 0 or 1;
/// enums as their underlying type, within the range `archive_enum<E>` declares; strings and vectors as
/// a u64 count, then the elements; std::array and std::span likewise, their count checked on read;
/// Eigen matrices and arrays as u32 scalar bytes, u64 rows, u64 cols, then the coefficients in storage
/// order (fixed dimensions, and all of them under `same_shape`, checked on read); a type with a
/// serialize as its fields, with nothing around them.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lans/core/archive_concepts.hpp"
#include "lans/core/record_io.hpp"

namespace lans {

/// @brief A value with the name read errors give it: `ar(field("rollouts", rollouts_))`.
template <class T>
struct named_field {
  const char* name;  ///< the field's name
  T value;           ///< a reference for an lvalue, the value itself for a temporary view
};
/// @brief Names `v` in the errors of a reading archive.
template <class T>
[[nodiscard]] named_field<T> field(const char* name, T&& v) {
  return {name, std::forward<T>(v)};
}

/// @brief An Eigen matrix whose every dimension a read must find as the matrix has it now.
template <class M>
struct shape_checked {
  M& matrix;  ///< the matrix, already of the expected shape when read
};
/// @brief Marks `m` so that a read refuses a stored shape other than `m`'s (e.g. a network's parameters).
template <class M>
[[nodiscard]] shape_checked<M> same_shape(M& m) {
  return {m};
}

namespace detail {

template <class T>
inline constexpr bool is_vector_v = false;
template <class T, class Al>
inline constexpr bool is_vector_v<std::vector<T, Al>> = true;
template <class T>
inline constexpr bool is_array_v = false;
template <class T, std::size_t N>
inline constexpr bool is_array_v<std::array<T, N>> = true;
template <class T>
inline constexpr bool is_span_v = false;
template <class T, std::size_t E>
inline constexpr bool is_span_v<std::span<T, E>> = true;
template <class T>
inline constexpr bool is_named_v = false;
template <class T>
inline constexpr bool is_named_v<named_field<T>> = true;
template <class T>
inline constexpr bool is_shape_checked_v = false;
template <class M>
inline constexpr bool is_shape_checked_v<shape_checked<M>> = true;

template <class T>
concept eigen_plain = std::is_base_of_v<Eigen::PlainObjectBase<T>, T>;
template <class T, class Ar>
concept member_serialize = requires(T& v, Ar& ar) {
  v.serialize(ar);
};
template <class T, class Ar>
concept free_serialize = requires(T& v, Ar& ar) {
  serialize(ar, v);
};

// Elements stored as their bytes in one piece: numbers other than bool, and trivially copyable types
// without padding (whose bytes are all value) that have no serialize of their own.
template <class T, class Ar>
inline constexpr bool bulk_v = (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) ||
                               (std::is_trivially_copyable_v<T> &&
                                std::has_unique_object_representations_v<T> && !std::is_enum_v<T> &&
                                !member_serialize<T, Ar> && !free_serialize<T, Ar>);

inline std::string shape_text(std::uint64_t rows, std::uint64_t cols) {
  return std::to_string(rows) + "×" + std::to_string(cols);
}

template <class Ar, class T>
void archive_value(Ar& ar, T& v);

// A count (of string bytes, vector elements) and, on read, its bound: `min_bytes` each in what is left.
template <class Ar>
std::uint64_t archive_count(Ar& ar, std::uint64_t count, std::uint64_t min_bytes, const char* what) {
  ar.bytes(&count, sizeof count);
  if constexpr (Ar::is_reading) {
    if (min_bytes > 0 && count > ar.remaining() / min_bytes)
      ar.fail("announces " + std::to_string(count) + " " + what + ", more than the " +
              std::to_string(ar.remaining()) + " bytes left in the record hold (truncated or corrupt)");
  }
  return count;
}

template <class Ar, class E>
void archive_elements(Ar& ar, E* data, std::uint64_t n) {
  if constexpr (bulk_v<E, Ar>) {
    if (n > 0) ar.bytes(data, static_cast<std::size_t>(n) * sizeof(E));
  } else {
    for (std::uint64_t k = 0; k < n; ++k) archive_value(ar, data[k]);
  }
}

template <class Ar, class M>
void archive_matrix(Ar& ar, M& m, bool same) {
  using S = typename M::Scalar;
  static_assert(std::is_arithmetic_v<S>, "lans archive: Eigen coefficients must be numbers or bool");
  std::uint32_t scalar = sizeof(S);
  const auto want_rows = static_cast<std::uint64_t>(m.rows()),
             want_cols = static_cast<std::uint64_t>(m.cols());
  std::uint64_t rows = want_rows, cols = want_cols;
  ar.bytes(&scalar, sizeof scalar);
  ar.bytes(&rows, sizeof rows);
  ar.bytes(&cols, sizeof cols);
  if constexpr (Ar::is_reading) {
    if (scalar != sizeof(S))
      ar.fail("holds " + std::to_string(scalar) + "-byte coefficients, this build reads " +
              std::to_string(sizeof(S)) + "-byte ones");
    const bool rows_fixed = same || M::RowsAtCompileTime != Eigen::Dynamic;
    const bool cols_fixed = same || M::ColsAtCompileTime != Eigen::Dynamic;
    if ((rows_fixed && rows != want_rows) || (cols_fixed && cols != want_cols))
      ar.fail("shape mismatch: " + shape_text(rows, cols) + " stored, " + shape_text(want_rows, want_cols) +
              " expected");
    if (rows > 0 && cols > 0 &&
        (rows > ar.remaining() / sizeof(S) || cols > ar.remaining() / (rows * sizeof(S))))
      ar.fail("a " + shape_text(rows, cols) + " matrix of " + std::to_string(sizeof(S)) +
              "-byte coefficients, more than the " + std::to_string(ar.remaining()) +
              " bytes left in the record (truncated or corrupt)");
    m.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  }
  const std::size_t n = static_cast<std::size_t>(rows * cols) * sizeof(S);
  if (n > 0) ar.bytes(m.data(), n);
  if constexpr (Ar::is_reading && std::is_same_v<S, bool>) {
    // A byte other than 0 or 1 is no bool: refused before anything reads it as one.
    const auto* b = reinterpret_cast<const unsigned char*>(m.data());
    for (std::size_t k = 0; k < n; ++k)
      if (b[k] > 1)
        ar.fail("coefficient " + std::to_string(k) + " is " + std::to_string(b[k]) + ", not a bool");
  }
}

// The one dispatch of both directions; `v` is const only when writing.
template <class Ar, class T>
void archive_value(Ar& ar, T& v) {
  using U = std::remove_cv_t<T>;
  // The writer never changes what it is given: the const_cast lets one serialize serve both directions.
  U& m = const_cast<U&>(v);
  if constexpr (is_named_v<U>) {
    ar.enter(m.name);
    archive_value(ar, m.value);
    ar.leave();
  } else if constexpr (is_shape_checked_v<U>) {
    archive_matrix(ar, m.matrix, true);
  } else if constexpr (member_serialize<U, Ar>) {
    m.serialize(ar);
  } else if constexpr (free_serialize<U, Ar>) {
    serialize(ar, m);
  } else if constexpr (std::is_same_v<U, bool>) {
    std::uint8_t b = 0;
    if constexpr (!Ar::is_reading) b = m ? 1 : 0;
    ar.bytes(&b, 1);
    if constexpr (Ar::is_reading) {
      if (b > 1) ar.fail("holds " + std::to_string(b) + ", not a bool (0 or 1)");
      m = b == 1;
    }
  } else if constexpr (std::is_enum_v<U>) {
    static_assert(ArchivableEnum<U>, "lans archive: declare the enum's range with lans::archive_enum<E>");
    using I = std::underlying_type_t<U>;
    I i = static_cast<I>(m);
    ar.bytes(&i, sizeof i);
    if constexpr (Ar::is_reading) {
      constexpr I lo = static_cast<I>(archive_enum<U>::min), hi = static_cast<I>(archive_enum<U>::max);
      if (i < lo || i > hi)
        ar.fail("holds " + std::to_string(i) + ", not a value of the enum (" + std::to_string(lo) + " to " +
                std::to_string(hi) + ")");
      m = static_cast<U>(i);
    }
  } else if constexpr (std::is_arithmetic_v<U>) {
    ar.bytes(&m, sizeof m);
  } else if constexpr (std::is_same_v<U, std::string>) {
    const std::uint64_t n = archive_count(ar, m.size(), 1, "string bytes");
    if constexpr (Ar::is_reading) m.resize(static_cast<std::size_t>(n));
    if (n > 0) ar.bytes(m.data(), static_cast<std::size_t>(n));
  } else if constexpr (is_vector_v<U>) {
    using E = typename U::value_type;
    const std::uint64_t n = archive_count(ar, m.size(), bulk_v<E, Ar> ? sizeof(E) : 1, "elements");
    if constexpr (Ar::is_reading) m.resize(static_cast<std::size_t>(n));
    archive_elements(ar, m.data(), n);
  } else if constexpr (is_array_v<U> || is_span_v<U>) {
    using E = std::remove_cv_t<typename U::value_type>;
    if constexpr (is_span_v<U>)
      static_assert(!Ar::is_reading || !std::is_const_v<typename U::element_type>,
                    "lans archive: a span read into must be writable");
    const std::uint64_t n = archive_count(ar, m.size(), 0, "elements");
    if constexpr (Ar::is_reading) {
      if (n != m.size())
        ar.fail("holds " + std::to_string(n) + " elements, this build reads " + std::to_string(m.size()));
    }
    archive_elements(ar, const_cast<E*>(m.data()), n);
  } else if constexpr (eigen_plain<U>) {
    archive_matrix(ar, m, false);
  } else {
    static_assert(sizeof(U) == 0, "lans archive: this type has no serialize and is no archivable built-in");
  }
}

// Sinks of output_archive: a record being streamed (record_writer), a string, or a tally.
class byte_tally {
 public:
  void add(const void*, std::size_t n) noexcept { n_ += n; }
  [[nodiscard]] std::uint64_t bytes() const noexcept { return n_; }

 private:
  std::uint64_t n_ = 0;
};

class string_sink {
 public:
  explicit string_sink(std::string& s) : s_(s) {}
  void add(const void* p, std::size_t n) { s_.append(static_cast<const char*>(p), n); }

 private:
  std::string& s_;
};

}  // namespace detail

/// @brief The writing archive: emits each value to `Sink` (anything with `add(const void*, size_t)`,
/// e.g. a `record_writer`, which streams it into a record without assembling the payload).
template <class Sink>
class output_archive {
 public:
  static constexpr bool is_reading = false;  ///< it writes

  /// @brief An archive writing to `sink`.
  explicit output_archive(Sink& sink) : sink_(sink) {}
  /// @brief Writes `values` in order.
  template <class... Ts>
  output_archive& operator()(Ts&&... values) {
    (detail::archive_value(*this, values), ...);
    return *this;
  }
  /// @brief Writes `n` bytes (the dispatch's primitive).
  void bytes(const void* p, std::size_t n) { sink_.add(p, n); }
  /// @brief Field names matter only to a reader.
  void enter(const char*) noexcept {}
  /// @brief See enter().
  void leave() noexcept {}

 private:
  Sink& sink_;
};

/// @brief The counting archive: the payload bytes a value's serialize writes, without writing them.
using size_archive = output_archive<detail::byte_tally>;

/// @brief The reading archive: fills values from a payload already verified (its record's checksum),
/// checking each read; errors are `record_error`s naming the context, the field and what is wrong.
class input_archive {
 public:
  static constexpr bool is_reading = true;  ///< it reads

  /// @brief An archive reading `payload`; errors begin with `context` (e.g. "state.bin: record TRNR").
  input_archive(std::string_view payload, std::string context)
      : payload_(payload), context_(std::move(context)) {}
  /// @brief Reads `values` in order.
  template <class... Ts>
  input_archive& operator()(Ts&&... values) {
    (detail::archive_value(*this, values), ...);
    return *this;
  }
  /// @brief Throws `record_error` unless every byte was read (a longer record is of another layout).
  void finish() const {
    if (remaining() > 0)
      fail(std::to_string(remaining()) +
           " bytes follow the last field (a record of another layout, or corrupt)");
  }
  /// @brief Bytes not yet read.
  [[nodiscard]] std::uint64_t remaining() const noexcept { return payload_.size() - at_; }
  /// @brief Reads `n` bytes into `p` (the dispatch's primitive); throws if fewer are left.
  void bytes(void* p, std::size_t n) {
    if (n > remaining())
      fail("needs " + std::to_string(n) + " bytes, the record has " + std::to_string(remaining()) +
           " left (truncated or corrupt)");
    std::memcpy(p, payload_.data() + at_, n);
    at_ += n;
  }
  /// @brief Enters the field `name` (for errors).
  void enter(const char* name) { path_.push_back(name); }
  /// @brief Leaves the innermost field.
  void leave() { path_.pop_back(); }
  /// @brief Throws `record_error("<context>: field <a.b>: <what> (payload byte <k> of <n>)")`.
  [[noreturn]] void fail(const std::string& what) const {
    std::string msg = context_;
    if (!path_.empty()) {
      msg += msg.empty() ? "field " : ": field ";
      for (std::size_t k = 0; k < path_.size(); ++k) msg.append(k ? "." : "").append(path_[k]);
    }
    msg.append(msg.empty() ? "" : ": ").append(what);
    msg += " (payload byte " + std::to_string(at_) + " of " + std::to_string(payload_.size()) + ")";
    throw record_error(msg);
  }

 private:
  std::string_view payload_;
  std::size_t at_ = 0;
  std::string context_;
  std::vector<const char*> path_;
};

/// @brief The payload bytes `v`'s archive takes.
template <class T>
[[nodiscard]] std::uint64_t archived_size(const T& v) {
  detail::byte_tally tally;
  size_archive ar(tally);
  ar(v);
  return tally.bytes();
}

/// @brief `v`'s archive as bytes (a payload held in memory: small records and tests).
template <class T>
[[nodiscard]] std::string to_archive_bytes(const T& v) {
  std::string out;
  detail::string_sink sink(out);
  output_archive<detail::string_sink> ar(sink);
  ar(v);
  return out;
}

/// @brief Fills `v` from all of `payload`; errors begin with `context`.
template <class T>
void from_archive_bytes(std::string_view payload, std::string context, T& v) {
  input_archive ar(payload, std::move(context));
  ar(v);
  ar.finish();
}

namespace detail {
template <class T>
std::uint64_t write_archive_record_of(std::ostream& os, const record_tag& tag, std::uint32_t version,
                                      const T& v, std::uint64_t size) {
  record_writer w(os, tag, version, size);
  output_archive<record_writer> ar(w);
  ar(v);
  w.finish();
  return w.checksum();
}
}  // namespace detail

/// @brief Writes one record whose payload is `v`'s archive, streamed into the stream (its size counted
/// first, so no payload is assembled); returns the record's checksum.
template <class T>
std::uint64_t write_archive_record(std::ostream& os, const record_tag& tag, std::uint32_t version,
                                   const T& v) {
  return detail::write_archive_record_of(os, tag, version, v, archived_size(v));
}

/// @brief Reads the next record, which must carry `tag` and `version`, into `v`; throws `record_error`
/// naming `where`, the record and the field. If `sum` is given it receives the verified checksum.
template <class T>
void read_archive_record(std::istream& is, const record_tag& tag, std::uint32_t version,
                         std::string_view where, T& v, std::uint64_t* sum = nullptr) {
  const std::string payload = read_record(is, tag, version, where, sum);
  from_archive_bytes(payload, detail::at_where(where) + "record " + tag_string(tag), v);
}

/// @brief A `RecordSink` writing records to a stream.
class record_stream {
 public:
  /// @brief A sink writing to `os`.
  explicit record_stream(std::ostream& os) : os_(os) {}
  /// @brief Writes a file's magic and version.
  void file_header(const std::array<char, 8>& magic, std::uint32_t version) {
    os_.write(magic.data(), magic.size());
    os_.write(reinterpret_cast<const char*>(&version), sizeof version);
    bytes_ += magic.size() + sizeof version;
  }
  /// @brief Writes one record of `v`; returns its checksum.
  template <class T>
  std::uint64_t operator()(const record_tag& tag, std::uint32_t version, const T& v) {
    const std::uint64_t n = archived_size(v);
    bytes_ += record_bytes(n);
    return detail::write_archive_record_of(os_, tag, version, v, n);
  }
  /// @brief Bytes written so far.
  [[nodiscard]] std::uint64_t bytes() const noexcept { return bytes_; }

 private:
  std::ostream& os_;
  std::uint64_t bytes_ = 0;
};

/// @brief A `RecordSink` that only counts the bytes a `record_stream` would write.
class record_count {
 public:
  /// @brief Counts a file's magic and version.
  void file_header(const std::array<char, 8>& magic, std::uint32_t version) noexcept {
    bytes_ += magic.size() + sizeof version;
  }
  /// @brief Counts one record of `v`; returns 0 (no checksum is computed).
  template <class T>
  std::uint64_t operator()(const record_tag&, std::uint32_t, const T& v) {
    bytes_ += record_bytes(archived_size(v));
    return 0;
  }
  /// @brief Bytes counted so far.
  [[nodiscard]] std::uint64_t bytes() const noexcept { return bytes_; }

 private:
  std::uint64_t bytes_ = 0;
};

}  // namespace lans
