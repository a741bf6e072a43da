#include "lans/nn/detail/gru_gates.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <vector>

using idx = lans::nn::index;
using lans::nn::matrix;

namespace {

template <class T>
constexpr idx ps = lans::nn::detail::gate_lanes<T>::size;

// Inputs of a batch of `cols` columns: gx, gh (3H), hp (H), and for the gradients d (H), the gates of a
// cell (3H) and ghn (H). The pre-activations reach past ±9, where Eigen's float logistic switches to exp.
template <class T>
struct column_inputs {
  matrix<T> gx, gh, hp, d, gates, ghn;
  column_inputs(idx h, idx cols)
      : gx(T(6) * matrix<T>::Random(3 * h, cols)),
        gh(T(6) * matrix<T>::Random(3 * h, cols)),
        hp(matrix<T>::Random(h, cols)),
        d(matrix<T>::Random(h, cols)),
        gates((matrix<T>::Random(3 * h, cols).array() * T(0.5) + T(0.5)).matrix()),
        ghn(T(3) * matrix<T>::Random(h, cols)) {
    gates.bottomRows(h) = T(2) * gates.bottomRows(h).array() - T(1);  // n lies in (-1, 1)
    // One saturated r (σ(12)) and one entry below Eigen's -9 cut-off, whatever the width.
    gx(0, 0) = T(10);
    gh(0, 0) = T(2);
    gx(1, 0) = T(-10);
    gh(1, 0) = T(-1);
  }
};

// The Eigen expressions the kernels replace, as the GRU wrote them (one pass over a block per gate).
template <class T>
void reference_cell(idx h, const column_inputs<T>& in, matrix<T>& gates, matrix<T>& out) {
  gates.resize(3 * h, in.gx.cols());
  out.resize(h, in.gx.cols());
  gates.topRows(2 * h).array() = (in.gx.topRows(2 * h) + in.gh.topRows(2 * h)).array().logistic();
  gates.bottomRows(h).array() =
      (in.gx.bottomRows(h).array() + gates.topRows(h).array() * in.gh.bottomRows(h).array()).tanh();
  out.array() = gates.bottomRows(h).array() +
                gates.middleRows(h, h).array() * (in.hp.array() - gates.bottomRows(h).array());
}

template <class T>
void reference_grads(idx h, const column_inputs<T>& in, matrix<T>& dgx, matrix<T>& dgh, matrix<T>& dz) {
  const idx cols = in.gx.cols();
  dgx.resize(3 * h, cols);
  dgh.resize(3 * h, cols);
  dz.resize(h, cols);
  for (idx j = 0; j < cols; ++j) {
    auto gx = dgx.col(j);
    auto gh = dgh.col(j);
    const auto r = in.gates.col(j).head(h).array();
    const auto z = in.gates.col(j).segment(h, h).array();
    const auto nn = in.gates.col(j).tail(h).array();
    const auto d = in.d.col(j).array();
    gx.tail(h).array() = d * (T(1) - z) * (T(1) - nn * nn);
    gh.tail(h).array() = gx.tail(h).array() * r;
    gh.head(h).array() = gx.tail(h).array() * in.ghn.col(j).array() * r * (T(1) - r);
    gh.segment(h, h).array() = d * (in.hp.col(j).array() - nn) * z * (T(1) - z);
    gx.head(2 * h) = gh.head(2 * h);
    dz.col(j).array() = d * z;
  }
}

template <class T>
void kernel_cell(idx h, const column_inputs<T>& in, matrix<T>& gates, matrix<T>& out) {
  gates.resize(3 * h, in.gx.cols());
  out.resize(h, in.gx.cols());
  for (idx j = 0; j < in.gx.cols(); ++j) {
    lans::nn::detail::gru_cell_column<T>(h, in.gx.col(j).data(), in.gh.col(j).data(), in.hp.col(j).data(),
                                         gates.col(j).data(), out.col(j).data());
  }
}

template <class T>
void kernel_grads(idx h, const column_inputs<T>& in, matrix<T>& dgx, matrix<T>& dgh, matrix<T>* dz,
                  const matrix<T>* d_add = nullptr) {
  const idx cols = in.gx.cols();
  dgx.resize(3 * h, cols);
  dgh.resize(3 * h, cols);
  if (dz != nullptr) dz->resize(h, cols);
  for (idx j = 0; j < cols; ++j) {
    lans::nn::detail::gru_gate_grads_column<T>(
        h, in.d.col(j).data(), d_add == nullptr ? nullptr : d_add->col(j).data(), in.gates.col(j).data(),
        in.hp.col(j).data(), in.ghn.col(j).data(), dgx.col(j).data(), dgh.col(j).data(),
        dz == nullptr ? nullptr : dz->col(j).data());
  }
}

template <class T>
bool same_bits(const matrix<T>& a, const matrix<T>& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

// Copies entries [0, h) of each of the `parts` stacked h-row parts of src into the first h rows of
// the parts of a taller column (h2 rows a part), zero elsewhere.
template <class T>
matrix<T> widen(const matrix<T>& src, idx h, idx h2, idx parts) {
  matrix<T> dst = matrix<T>::Zero(parts * h2, src.cols());
  for (idx k = 0; k < parts; ++k) dst.middleRows(k * h2, h) = src.middleRows(k * h, h);
  return dst;
}

// The inverse: the first h rows of each h2-row part of src.
template <class T>
matrix<T> narrow(const matrix<T>& src, idx h2, idx h, idx parts) {
  matrix<T> dst(parts * h, src.cols());
  for (idx k = 0; k < parts; ++k) dst.middleRows(k * h, h) = src.middleRows(k * h2, h);
  return dst;
}

}  // namespace

// The kernels fuse each multiply-add that GCC contracts in the expressions they replace when it optimises
// (-O2 and above, under its default -ffp-contract=fast), which is where lans-train's numbers stayed the
// same; at -O0 or -O1, or with another compiler, the expressions round each product on its own. So the
// comparison is within that one rounding: at most eps |r gh_n| on the pre-activation of n, which tanh
// and the state update do not enlarge, and eps on 1 - n^2.
TEST_CASE_TEMPLATE("the gate kernels compute the GRU's formulas as Eigen's expressions do", T, float,
                   double) {
  for (const idx h : {ps<T>, 2 * ps<T>, idx{32}, idx{128}}) {
    CAPTURE(h);
    const column_inputs<T> in(h, 5);
    const T tol = T(4) * std::numeric_limits<T>::epsilon() * (T(1) + in.gh.cwiseAbs().maxCoeff());
    matrix<T> g_ref, o_ref, g, o;
    reference_cell(h, in, g_ref, o_ref);
    kernel_cell(h, in, g, o);
    CHECK((g - g_ref).cwiseAbs().maxCoeff() <= tol);
    CHECK((o - o_ref).cwiseAbs().maxCoeff() <= tol);
    // The inputs reach both ends of the logistic: the comparison covers its exp branch too.
    CHECK(g_ref.topRows(2 * h).minCoeff() < T(1e-3));
    CHECK(g_ref.topRows(2 * h).maxCoeff() > T(0.999));

    matrix<T> dgx_ref, dgh_ref, dz_ref, dgx, dgh, dz;
    reference_grads(h, in, dgx_ref, dgh_ref, dz_ref);
    kernel_grads(h, in, dgx, dgh, &dz);
    CHECK((dgx - dgx_ref).cwiseAbs().maxCoeff() <= tol);
    CHECK((dgh - dgh_ref).cwiseAbs().maxCoeff() <= tol);
    CHECK(same_bits(dz, dz_ref));  // d z: one product, no sum
    CHECK(dgh_ref.cwiseAbs().maxCoeff() > T(0.05));
    matrix<T> dgx2, dgh2;
    kernel_grads<T>(h, in, dgx2, dgh2, nullptr);
    CHECK(same_bits(dgx2, dgx));
    CHECK(same_bits(dgh2, dgh));
    // Without dgh (an input gradient alone) dgx and d z keep their bits.
    matrix<T> dgx4(3 * h, in.d.cols()), dz4(h, in.d.cols());
    for (idx j = 0; j < in.d.cols(); ++j) {
      lans::nn::detail::gru_gate_grads_column<T>(h, in.d.col(j).data(), nullptr, in.gates.col(j).data(),
                                                 in.hp.col(j).data(), in.ghn.col(j).data(),
                                                 dgx4.col(j).data(), nullptr, dz4.col(j).data());
    }
    CHECK(same_bits(dgx4, dgx));
    CHECK(same_bits(dz4, dz));

    // With d_add the kernel's d is d + d_add, summed as Eigen sums it (BPTT's dh += dout).
    const matrix<T> d_add = matrix<T>::Random(h, in.d.cols());
    column_inputs<T> summed = in;
    summed.d += d_add;
    matrix<T> dgx_s, dgh_s, dz_s, dgx3, dgh3, dz3;
    kernel_grads(h, summed, dgx_s, dgh_s, &dz_s);
    kernel_grads(h, in, dgx3, dgh3, &dz3, &d_add);
    CHECK(same_bits(dgx3, dgx_s));
    CHECK(same_bits(dgh3, dgh_s));
    CHECK(same_bits(dz3, dz_s));
    CHECK(!same_bits(dz3, dz));
  }
}

// A width that is not a multiple of the packet: the last entries go through a padded packet, so each
// gets the bits that the same inputs get inside a full packet of a wider column.
TEST_CASE_TEMPLATE("the last, partial packet of a column computes as a full one", T, float, double) {
  for (const idx h : {idx{1}, idx{3}, ps<T> + 3, 3 * ps<T> - 1}) {
    CAPTURE(h);
    const idx h2 = ((h + ps<T> - 1) / ps<T>)*ps<T> + ps<T>;
    const column_inputs<T> in(h, 4);
    column_inputs<T> wide(h2, 4);
    wide.gx = widen(in.gx, h, h2, 3);
    wide.gh = widen(in.gh, h, h2, 3);
    wide.gates = widen(in.gates, h, h2, 3);
    wide.hp = widen(in.hp, h, h2, 1);
    wide.d = widen(in.d, h, h2, 1);
    wide.ghn = widen(in.ghn, h, h2, 1);

    matrix<T> g, o, gw, ow;
    kernel_cell(h, in, g, o);
    kernel_cell(h2, wide, gw, ow);
    CHECK(same_bits(g, narrow(gw, h2, h, 3)));
    CHECK(same_bits(o, matrix<T>(ow.topRows(h))));

    matrix<T> dgx, dgh, dz, dgxw, dghw, dzw;
    kernel_grads(h, in, dgx, dgh, &dz);
    kernel_grads(h2, wide, dgxw, dghw, &dzw);
    CHECK(same_bits(dgx, narrow(dgxw, h2, h, 3)));
    CHECK(same_bits(dgh, narrow(dghw, h2, h, 3)));
    CHECK(same_bits(dz, matrix<T>(dzw.topRows(h))));

    // Nothing is written past a column's end, which the next column's first entries would show.
    const T sentinel = T(7);
    std::vector<T> gates_out(3 * h + ps<T>, sentinel), out(h + ps<T>, sentinel);
    std::vector<T> gx_out(3 * h + ps<T>, sentinel), gh_out(3 * h + ps<T>, sentinel),
        dz_out(h + ps<T>, sentinel);
    lans::nn::detail::gru_cell_column<T>(h, in.gx.data(), in.gh.data(), in.hp.data(), gates_out.data(),
                                         out.data());
    lans::nn::detail::gru_gate_grads_column<T>(h, in.d.data(), nullptr, in.gates.data(), in.hp.data(),
                                               in.ghn.data(), gx_out.data(), gh_out.data(), dz_out.data());
    for (idx k = 0; k < ps<T>; ++k) {
      CHECK(gates_out[3 * h + k] == sentinel);
      CHECK(gx_out[3 * h + k] == sentinel);
      CHECK(gh_out[3 * h + k] == sentinel);
      CHECK(out[h + k] == sentinel);
      CHECK(dz_out[h + k] == sentinel);
    }
    CHECK(out[h - 1] == o(h - 1, 0));
  }
}
