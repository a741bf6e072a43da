/// @file serialize.hpp
/// @brief Networks and Adam states as archived fields (core/archive.hpp), and one network as one record.
///
/// A `Network` is archived as its shape signature (`shape()`; a record of a network of other sizes is
/// refused naming both signatures) and its parameters, an `adam` as its step count and its two moment
/// vectors, `with_adam(net, opt)` as both. There is no framing or checksum here: a network is a field of
/// the record that holds it (the agent's AGNT record), whose one checksum covers it.
///
/// `save`/`load` write and read one network as a record of its own (tag NNET, or NNAD with its Adam
/// state), so that a stream can hold several; a failed load leaves the network and the optimiser as they
/// were.
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "lans/core/archive.hpp"
#include "lans/core/record_io.hpp"
#include "lans/nn/adam.hpp"
#include "lans/nn/network_concepts.hpp"

namespace lans::nn {

/// @brief Version of the NNET and NNAD records (3: the archive's fields; 2: the LANSNET framing). A
/// record of another version is refused naming its version.
inline constexpr std::uint32_t serialize_version = 3;

namespace detail {
inline std::string shape_string(const std::vector<std::int64_t>& s) {
  std::string out = "{";
  for (std::size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "}";
}
}  // namespace detail

/// @brief The fields of a network: its shape signature (checked on read) and its parameters.
template <lans::Archive Ar, Network N>
void serialize(Ar& ar, N& net) {
  const std::vector<std::int64_t> expected = net.shape();
  std::vector<std::int64_t> shape = expected;
  ar(field("shape", shape));
  if constexpr (Ar::is_reading) {
    if (shape != expected)
      ar.fail("shape mismatch: the record has " + detail::shape_string(shape) + ", the network expects " +
              detail::shape_string(expected));
  }
  ar(field("parameters", same_shape(net.params())));
}

/// @brief The fields of an Adam state: its step count and moments (of the sizes it has).
template <lans::Archive Ar, class T>
void serialize(Ar& ar, adam<T>& opt) {
  std::uint64_t steps = opt.steps();
  ar(field("steps", steps), field("m", same_shape(opt.m())), field("v", same_shape(opt.v())));
  if constexpr (Ar::is_reading) opt.set_steps(steps);
}

/// @brief A network and its optimiser, archived together (`with_adam`).
template <Network N>
struct network_with_adam {
  N& net;                         ///< the network
  adam<typename N::scalar>& opt;  ///< its optimiser
  /// @brief The network's fields, then the optimiser's.
  template <lans::Archive Ar>
  void serialize(Ar& ar) {
    ar(field("network", net), field("adam", opt));
  }
};

/// @brief `net` with `opt` as one archived value: `ar(field("actor", with_adam(actor, actor_opt)))`.
template <Network N>
[[nodiscard]] network_with_adam<N> with_adam(N& net, adam<typename N::scalar>& opt) {
  return {net, opt};
}

/// @brief Tag of a record holding one network's parameters.
inline constexpr record_tag network_tag = make_tag("NNET");
/// @brief Tag of a record holding one network with its Adam state.
inline constexpr record_tag network_adam_tag = make_tag("NNAD");

/// @brief Writes one NNET record with the network's parameters.
template <Network N>
void save(std::ostream& os, const N& net) {
  write_archive_record(os, network_tag, serialize_version, net);
}

/// @brief Writes one NNAD record with the network's parameters and the optimiser's moments and steps.
template <Network N>
void save(std::ostream& os, const N& net, const adam<typename N::scalar>& opt) {
  write_archive_record(os, network_adam_tag, serialize_version,
                       with_adam(const_cast<N&>(net), const_cast<adam<typename N::scalar>&>(opt)));
}

/// @brief Reads one NNET record into `net`; throws `record_error` naming the field (and leaves `net`
/// unchanged) on a record of another shape, corrupt or short.
template <Network N>
void load(std::istream& is, N& net) {
  N next = net;
  read_archive_record(is, network_tag, serialize_version, "lans::nn::load", next);
  net = std::move(next);
}

/// @brief Reads one NNAD record into `net` and `opt`; throws `record_error` as load(is, net) does.
template <Network N>
void load(std::istream& is, N& net, adam<typename N::scalar>& opt) {
  N next = net;
  adam<typename N::scalar> next_opt = opt;
  auto both = with_adam(next, next_opt);
  read_archive_record(is, network_adam_tag, serialize_version, "lans::nn::load", both);
  net = std::move(next);
  opt = std::move(next_opt);
}

}  // namespace lans::nn
