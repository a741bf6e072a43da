/// @file gru_gates.hpp
/// @brief The GRU's elementwise gate arithmetic, one pass over a column: the cell forward and the gate
/// gradients.
///
/// Each function reads and writes one column (H, 2H or 3H contiguous entries) in packets, every gate and
/// gradient of a packet computed while its inputs are in registers. Eigen's expressions took a pass over
/// the column per gate (six passes per column in BPTT, with a peel for alignment in each); at the App. B
/// width of 128 units a column is 8 AVX-512 packets, so the passes' overhead was a large part of the work.
/// The operations and their order are those of the expressions they replace, and each product that GCC
/// fused with a sum into an FMA there when optimising (-ffp-contract=fast, its default) is an explicit
/// pmadd here (a multiply and an add on targets without FMA, as the expressions were): an optimised
/// build gives the same bits as the expressions did, at any optimisation level. A column's last
/// H mod (packet size) entries run as one packet through a zero-padded buffer, so every entry takes the
/// packet path whatever the width and the column's alignment.
#pragma once

#include <algorithm>

#include <Eigen/Core>

#include "lans/nn/types.hpp"

namespace lans::nn::detail {

template <class T>
struct gate_lanes {
  using packet = typename Eigen::internal::packet_traits<T>::type;
  static constexpr index size = Eigen::internal::unpacket_traits<packet>::size;

  // A whole packet of entries [i, i + size).
  struct full {
    index i;
    [[nodiscard]] packet load(const T* p) const { return Eigen::internal::ploadu<packet>(p + i); }
    void store(T* p, const packet& v) const { Eigen::internal::pstoreu(p + i, v); }
  };
  // The last `count` < size entries, through a buffer whose other lanes are 0.
  struct partial {
    index i;
    index count;
    [[nodiscard]] packet load(const T* p) const {
      alignas(64) T buf[size] = {};
      std::copy_n(p + i, count, buf);
      return Eigen::internal::ploadu<packet>(buf);
    }
    void store(T* p, const packet& v) const {
      alignas(64) T buf[size];
      Eigen::internal::pstoreu(buf, v);
      std::copy_n(buf, count, p + i);
    }
  };

  // f(lanes) for every packet of [0, n): full packets, then at most one partial.
  template <class F>
  static void each(index n, F&& f) {
    index i = 0;
    for (; i + size <= n; i += size) f(full{i});
    if (i < n) f(partial{i, n - i});
  }

  // A unary functor of Eigen's on a packet, as Eigen evaluates it: its packet form where it has one,
  // else its scalar form lane by lane (e.g. tanh of double, which Eigen 3.4 does not vectorise).
  template <class Op>
  [[nodiscard]] static packet apply(const Op& op, const packet& x) {
    if constexpr (Eigen::internal::functor_traits<Op>::PacketAccess) {
      return op.packetOp(x);
    } else {
      alignas(64) T buf[size];
      Eigen::internal::pstoreu(buf, x);
      for (index k = 0; k < size; ++k) buf[k] = op(buf[k]);
      return Eigen::internal::ploadu<packet>(buf);
    }
  }
};

/// @brief One column of the GRU cell: gates (3H: r, z, n) and the new state out (H) from gx = W_ih x + b_ih
/// and gh = W_hh h + b_hh (3H each) and the previous state hp (H).
///
/// r = σ(gx_r + gh_r), z = σ(gx_z + gh_z), n = tanh(gx_n + r gh_n), out = n + z (hp − n). out may not
/// alias hp.
template <class T>
inline void gru_cell_column(index h, const T* gx, const T* gh, const T* hp, T* gates, T* out) {
  namespace ei = Eigen::internal;
  using L = gate_lanes<T>;
  const ei::scalar_logistic_op<T> sigma;
  const ei::scalar_tanh_op<T> tanh_op;
  L::each(h, [&](const auto& at) {
    const auto r = L::apply(sigma, ei::padd(at.load(gx), at.load(gh)));
    const auto z = L::apply(sigma, ei::padd(at.load(gx + h), at.load(gh + h)));
    const auto n = L::apply(tanh_op, ei::pmadd(r, at.load(gh + 2 * h), at.load(gx + 2 * h)));
    at.store(gates, r);
    at.store(gates + h, z);
    at.store(gates + 2 * h, n);
    at.store(out, ei::pmadd(z, ei::psub(at.load(hp), n), n));
  });
}

/// @brief One column of the GRU's gate gradients from d = dL/dh' (H; plus d_add, H, unless null: BPTT's
/// running gradient and the layers' above), the gates (3H), the previous state hp (H) and
/// ghn = W_hn h + b_hn (H): dgx and, unless null, dgh (3H each), and d z into dh_direct (H) unless null.
///
/// With a_n the pre-activation of n: dgx_n = d (1 − z)(1 − n²), dgh_n = dgx_n r,
/// dgh_r = dgx_n ghn r (1 − r), dgh_z = d (hp − n) z (1 − z), dgx_r = dgh_r, dgx_z = dgh_z.
template <class T>
inline void gru_gate_grads_column(index h, const T* d, const T* d_add, const T* gates, const T* hp,
                                  const T* ghn, T* dgx, T* dgh, T* dh_direct) {
  namespace ei = Eigen::internal;
  using L = gate_lanes<T>;
  const auto one = ei::pset1<typename L::packet>(T(1));
  L::each(h, [&](const auto& at) {
    const auto dv = d_add == nullptr ? at.load(d) : ei::padd(at.load(d), at.load(d_add));
    const auto r = at.load(gates);
    const auto z = at.load(gates + h);
    const auto n = at.load(gates + 2 * h);
    const auto gxn = ei::pmul(ei::pmul(dv, ei::psub(one, z)), ei::pmadd(ei::pnegate(n), n, one));
    const auto ghr = ei::pmul(ei::pmul(ei::pmul(gxn, at.load(ghn)), r), ei::psub(one, r));
    const auto ghz = ei::pmul(ei::pmul(ei::pmul(dv, ei::psub(at.load(hp), n)), z), ei::psub(one, z));
    at.store(dgx + 2 * h, gxn);
    if (dgh != nullptr) {
      at.store(dgh + 2 * h, ei::pmul(gxn, r));
      at.store(dgh, ghr);
      at.store(dgh + h, ghz);
    }
    at.store(dgx, ghr);
    at.store(dgx + h, ghz);
    if (dh_direct != nullptr) at.store(dh_direct, ei::pmul(dv, z));
  });
}

}  // namespace lans::nn::detail
