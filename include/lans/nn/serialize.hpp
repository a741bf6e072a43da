/// @file serialize.hpp
/// @brief Versioned binary save/load of a network's parameters and, optionally, its Adam state.
///
/// One record per network, so a checkpoint can hold several records in one stream. Layout
/// (little-endian, as written by x86-64):
///
///     char[8]  magic "LANSNET\0"
///     u32      format version (1)
///     u32      scalar size in bytes (4 float, 8 double)
///     u32      flags: bit 0 set when Adam state follows the parameters
///     u32      n, the length of the shape signature
///     i64[n]   shape signature (Network::shape())
///     u64      parameter count P
///     u64      Adam step count (0 without Adam state)
///     u64      XXH64 checksum (core/checksum.hpp) of everything from the shape to the end of the payload
///     T[P]     parameters, then (with Adam) T[P] first moments and T[P] second moments
///
/// load() reads the whole record and validates it before it writes anything, so a failed load leaves
/// the network and the optimiser as they were.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lans/core/checksum.hpp"
#include "lans/nn/adam.hpp"
#include "lans/nn/network_concepts.hpp"

namespace lans::nn {

/// @brief Why a load failed.
enum class serialize_errc { bad_magic, bad_version, shape_mismatch, bad_checksum, truncated, io };

/// @brief Thrown by save/load; what() names the cause and the values involved, code() classifies it.
class serialize_error : public std::runtime_error {
 public:
  /// @brief An error of kind `code` with message `msg`.
  serialize_error(serialize_errc code, const std::string& msg) : std::runtime_error(msg), code_(code) {}
  /// @brief The kind of failure.
  [[nodiscard]] serialize_errc code() const noexcept { return code_; }

 private:
  serialize_errc code_;
};

/// @brief Format version written by save().
inline constexpr std::uint32_t serialize_version = 2;

namespace detail {

inline constexpr std::array<char, 8> serialize_magic = {'L', 'A', 'N', 'S', 'N', 'E', 'T', '\0'};

using lans::detail::checksum64;

inline std::string shape_string(const std::vector<std::int64_t>& s) {
  std::string out = "{";
  for (std::size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "}";
}

template <class V>
void write_pod(std::ostream& os, const V& v, checksum64* sum = nullptr) {
  os.write(reinterpret_cast<const char*>(&v), sizeof(V));
  if (sum != nullptr) sum->add(&v, sizeof(V));
}

inline void read_bytes(std::istream& is, void* dst, std::size_t n, const char* what) {
  is.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
  if (static_cast<std::size_t>(is.gcount()) != n) {
    throw serialize_error(serialize_errc::truncated,
                          std::string("lans::nn::load: truncated record: stream ended in ") + what + " (" +
                              std::to_string(is.gcount()) + " of " + std::to_string(n) + " bytes)");
  }
}

template <class V>
V read_pod(std::istream& is, const char* what) {
  V v{};
  read_bytes(is, &v, sizeof(V), what);
  return v;
}

template <Network N>
void save_impl(std::ostream& os, const N& net, const adam<typename N::scalar>* opt) {
  using T = typename N::scalar;
  if (opt != nullptr && opt->size() != net.param_count()) {
    throw serialize_error(serialize_errc::shape_mismatch,
                          "lans::nn::save: optimiser size " + std::to_string(opt->size()) +
                              " != parameter count " + std::to_string(net.param_count()));
  }
  const std::vector<std::int64_t> shape = net.shape();
  const auto np = static_cast<std::uint64_t>(net.param_count());
  const std::uint64_t steps = opt != nullptr ? opt->steps() : 0;
  checksum64 sum;
  sum.add(shape.data(), shape.size() * sizeof(std::int64_t));
  sum.add(&np, sizeof np);
  sum.add(&steps, sizeof steps);
  sum.add(net.params().data(), np * sizeof(T));
  if (opt != nullptr) {
    sum.add(opt->m().data(), np * sizeof(T));
    sum.add(opt->v().data(), np * sizeof(T));
  }
  os.write(serialize_magic.data(), serialize_magic.size());
  write_pod(os, serialize_version);
  write_pod(os, static_cast<std::uint32_t>(sizeof(T)));
  write_pod(os, static_cast<std::uint32_t>(opt != nullptr ? 1U : 0U));
  write_pod(os, static_cast<std::uint32_t>(shape.size()));
  os.write(reinterpret_cast<const char*>(shape.data()),
           static_cast<std::streamsize>(shape.size() * sizeof(std::int64_t)));
  write_pod(os, np);
  write_pod(os, steps);
  write_pod(os, sum.value());
  os.write(reinterpret_cast<const char*>(net.params().data()), static_cast<std::streamsize>(np * sizeof(T)));
  if (opt != nullptr) {
    os.write(reinterpret_cast<const char*>(opt->m().data()), static_cast<std::streamsize>(np * sizeof(T)));
    os.write(reinterpret_cast<const char*>(opt->v().data()), static_cast<std::streamsize>(np * sizeof(T)));
  }
  if (!os) throw serialize_error(serialize_errc::io, "lans::nn::save: the output stream failed");
}

template <Network N>
void load_impl(std::istream& is, N& net, adam<typename N::scalar>* opt) {
  using T = typename N::scalar;
  std::array<char, 8> magic{};
  read_bytes(is, magic.data(), magic.size(), "the magic");
  if (magic != serialize_magic) {
    throw serialize_error(serialize_errc::bad_magic, "lans::nn::load: bad magic: not a lans network record");
  }
  const auto version = read_pod<std::uint32_t>(is, "the version");
  if (version != serialize_version) {
    throw serialize_error(serialize_errc::bad_version,
                          "lans::nn::load: format version " + std::to_string(version) +
                              " is not supported (expected " + std::to_string(serialize_version) + ")");
  }
  const auto scalar_bytes = read_pod<std::uint32_t>(is, "the scalar size");
  const auto flags = read_pod<std::uint32_t>(is, "the flags");
  const auto n_shape = read_pod<std::uint32_t>(is, "the shape length");
  if (n_shape > 1024) {
    throw serialize_error(serialize_errc::shape_mismatch,
                          "lans::nn::load: shape length " + std::to_string(n_shape) + " is implausible");
  }
  std::vector<std::int64_t> shape(n_shape);
  read_bytes(is, shape.data(), n_shape * sizeof(std::int64_t), "the shape");
  const auto np = read_pod<std::uint64_t>(is, "the parameter count");
  const auto steps = read_pod<std::uint64_t>(is, "the optimiser step count");
  const auto checksum = read_pod<std::uint64_t>(is, "the checksum");
  if (scalar_bytes != sizeof(T)) {
    throw serialize_error(serialize_errc::shape_mismatch,
                          "lans::nn::load: scalar size mismatch: file has " + std::to_string(scalar_bytes) +
                              "-byte scalars, network " + std::to_string(sizeof(T)));
  }
  const std::vector<std::int64_t> expected = net.shape();
  if (shape != expected || np != static_cast<std::uint64_t>(net.param_count())) {
    throw serialize_error(serialize_errc::shape_mismatch, "lans::nn::load: shape mismatch: file has " +
                                                              shape_string(shape) + ", network expects " +
                                                              shape_string(expected));
  }
  const bool has_opt = (flags & 1U) != 0;
  if (opt != nullptr && !has_opt) {
    throw serialize_error(serialize_errc::shape_mismatch,
                          "lans::nn::load: optimiser state requested but the record holds parameters only");
  }
  const auto n = static_cast<index>(np);
  vector<T> p(n), m, v;
  read_bytes(is, p.data(), np * sizeof(T), "the parameters");
  if (has_opt) {
    m.resize(n);
    v.resize(n);
    read_bytes(is, m.data(), np * sizeof(T), "the optimiser first moments");
    read_bytes(is, v.data(), np * sizeof(T), "the optimiser second moments");
  }
  checksum64 sum;
  sum.add(shape.data(), shape.size() * sizeof(std::int64_t));
  sum.add(&np, sizeof np);
  sum.add(&steps, sizeof steps);
  sum.add(p.data(), np * sizeof(T));
  if (has_opt) {
    sum.add(m.data(), np * sizeof(T));
    sum.add(v.data(), np * sizeof(T));
  }
  if (sum.value() != checksum) {
    throw serialize_error(serialize_errc::bad_checksum,
                          "lans::nn::load: checksum mismatch: stored " + std::to_string(checksum) +
                              ", computed " + std::to_string(sum.value()) + " (corrupt record)");
  }
  if (opt != nullptr && opt->size() != n) {
    throw serialize_error(serialize_errc::shape_mismatch, "lans::nn::load: optimiser size " +
                                                              std::to_string(opt->size()) +
                                                              " != parameter count " + std::to_string(n));
  }
  // Everything validated: commit.
  net.params().swap(p);
  if (opt != nullptr) {
    opt->m().swap(m);
    opt->v().swap(v);
    opt->set_steps(steps);
  }
}

}  // namespace detail

/// @brief Writes one record with the network's parameters.
template <Network N>
void save(std::ostream& os, const N& net) {
  detail::save_impl(os, net, nullptr);
}

/// @brief Writes one record with the network's parameters and the optimiser's moments and step count.
template <Network N>
void save(std::ostream& os, const N& net, const adam<typename N::scalar>& opt) {
  detail::save_impl(os, net, &opt);
}

/// @brief Reads one record into net (optimiser state in the record, if any, is skipped); throws
/// serialize_error.
template <Network N>
void load(std::istream& is, N& net) {
  detail::load_impl(is, net, nullptr);
}

/// @brief Reads one record into net and opt; the record must hold optimiser state. Throws serialize_error.
template <Network N>
void load(std::istream& is, N& net, adam<typename N::scalar>& opt) {
  detail::load_impl(is, net, &opt);
}

}  // namespace lans::nn
