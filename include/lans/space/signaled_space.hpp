/// @file signaled_space.hpp
/// @brief Signaled state spaces (Def. 1): S = S_1 ⊕ … ⊕ S_n with compile-time channel dimensions.
#pragma once

#include <array>
#include <cstddef>

#include <Eigen/Core>

namespace lans {

/// @brief A state space split into channels of compile-time dimensions `Dims...` (Def. 1).
///
/// Channels are contiguous, in order, in the flat state vector: channel i occupies
/// coordinates [offset(i), offset(i) + channel_dim(i)).
template <int... Dims>
struct signaled_space {
  static_assert(sizeof...(Dims) > 0,
                "lans::signaled_space: a signaled state space needs at least one channel");
  static_assert(((Dims > 0) && ...), "lans::signaled_space: every channel dimension must be positive");

  /// @brief Number of channels n.
  static constexpr int n_channels = static_cast<int>(sizeof...(Dims));
  /// @brief Total dimension Σ dim S_i.
  static constexpr int dim = (Dims + ...);
  /// @brief Dimension of each channel.
  static constexpr std::array<int, n_channels> dims{Dims...};
  /// @brief First coordinate of each channel in the flat state vector.
  static constexpr std::array<int, n_channels> offsets = [] {
    std::array<int, n_channels> o{};
    int acc = 0;
    for (int i = 0; i < n_channels; ++i) {
      o[static_cast<std::size_t>(i)] = acc;
      acc += dims[static_cast<std::size_t>(i)];
    }
    return o;
  }();
  /// @brief Channel that owns each coordinate of the flat state vector.
  static constexpr std::array<int, dim> channel_of_coordinate = [] {
    std::array<int, dim> c{};
    for (int i = 0; i < n_channels; ++i)
      for (int j = 0; j < dims[static_cast<std::size_t>(i)]; ++j)
        c[static_cast<std::size_t>(offsets[static_cast<std::size_t>(i)] + j)] = i;
    return c;
  }();

  /// @brief Dimension of channel i.
  static constexpr int channel_dim(int i) { return dims[static_cast<std::size_t>(i)]; }
  /// @brief Offset of channel i.
  static constexpr int offset(int i) { return offsets[static_cast<std::size_t>(i)]; }

  /// @brief Fixed-size view of channel I of a flat state vector.
  template <int I, class Derived>
  static auto channel(Eigen::MatrixBase<Derived>& x) {
    static_assert(I >= 0 && I < n_channels, "lans::signaled_space::channel: channel index out of range");
    static_assert(Derived::RowsAtCompileTime == dim || Derived::RowsAtCompileTime == Eigen::Dynamic,
                  "lans::signaled_space::channel: vector dimension does not match the space");
    return x.template segment<dims[I]>(offsets[I]);
  }
  /// @brief Read-only fixed-size view of channel I.
  template <int I, class Derived>
  static auto channel(const Eigen::MatrixBase<Derived>& x) {
    static_assert(I >= 0 && I < n_channels, "lans::signaled_space::channel: channel index out of range");
    static_assert(Derived::RowsAtCompileTime == dim || Derived::RowsAtCompileTime == Eigen::Dynamic,
                  "lans::signaled_space::channel: vector dimension does not match the space");
    return x.template segment<dims[I]>(offsets[I]);
  }
  /// @brief Dynamic-size view of channel i (run-time index).
  template <class Derived>
  static auto channel(Eigen::MatrixBase<Derived>& x, int i) {
    return x.segment(offset(i), channel_dim(i));
  }
  /// @brief Read-only dynamic-size view of channel i (run-time index).
  template <class Derived>
  static auto channel(const Eigen::MatrixBase<Derived>& x, int i) {
    return x.segment(offset(i), channel_dim(i));
  }
};

}  // namespace lans
