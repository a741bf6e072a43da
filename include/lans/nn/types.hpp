/// @file types.hpp
/// @brief Matrix aliases and the sequence-batch layout shared by every lans::nn network.
///
/// Layout (binding for the whole project): a batch of B sequences of length L is a column-major
/// `features x (L*B)` matrix, time-major, column index = t*B + b, so time slice t is the
/// contiguous block `cols(t*B, B)`. Masks are `1 x (L*B)` arrays in the same column order,
/// 1 for a valid step and 0 for a padded one.
#pragma once

#include <Eigen/Core>

namespace lans::nn {

/// @brief Index type of all sizes (Eigen's signed index).
using index = Eigen::Index;

/// @brief Column-major dynamic matrix; the type of every activation and sequence batch.
template <class T>
using matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

/// @brief Dynamic column vector; the type of flat parameter, gradient and optimiser vectors.
template <class T>
using vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;

/// @brief Dynamic row vector; one value per column of a sequence batch (Q-values, log-probs).
template <class T>
using row_vector = Eigen::Matrix<T, 1, Eigen::Dynamic>;

/// @brief Validity mask of a sequence batch, length L*B in column order, entries 0 or 1.
template <class T>
using row_mask = Eigen::Array<T, 1, Eigen::Dynamic>;

}  // namespace lans::nn
