/// @file error.hpp
/// @brief Argument checks that throw `std::invalid_argument` naming the parameter and its value.
#pragma once

#include <charconv>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace lans {

namespace detail {
/// @brief A value as the user would have written it: numbers in the shortest form that reads back to
/// the same value (`std::to_chars`), so 0.9 prints as "0.9", never "0.90000000000000002".
template <class V>
[[nodiscard]] std::string format_value(const V& v) {
  if constexpr (std::is_arithmetic_v<V> && !std::is_same_v<V, bool>) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  } else {
    std::ostringstream os;
    os << v;
    return os.str();
  }
}

/// @brief A computed value (not one the user wrote) to `digits` significant digits, e.g. ω̃ = 0.3917.
[[nodiscard]] inline std::string format_significant(double v, int digits) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  return std::string(buf, r.ptr);
}
}  // namespace detail

/// @brief `s` in double quotes, as error messages show a text value: `"gamma(1,1)"`.
// Built by appends: GCC 12 reports a false -Wrestrict for "\"" + std::string(s) + "\"".
[[nodiscard]] inline std::string quoted(std::string_view s) {
  std::string q;
  q.reserve(s.size() + 2);
  q.push_back('"');
  q.append(s);
  q.push_back('"');
  return q;
}

/// @brief Throws `std::invalid_argument("<where>: <name> = <value> <requirement>")`.
template <class V>
[[noreturn]] void throw_invalid(std::string_view where, std::string_view name, const V& value,
                                std::string_view requirement) {
  std::string msg;
  msg.append(where).append(": ").append(name).append(" = ").append(detail::format_value(value));
  msg.append(" ").append(requirement);
  throw std::invalid_argument(msg);
}

/// @brief Checks that `name`, of shape got_rows x got_cols, is rows x cols, else throws
/// `"<where>: <name> is R x C, must be rows x cols (<meaning>)"`, e.g. meaning "obs_dim x N".
///
/// Both dimensions are in the message, so a wrong row count is never reported as a column count.
inline void require_dims(std::string_view where, std::string_view name, std::ptrdiff_t got_rows,
                         std::ptrdiff_t got_cols, std::ptrdiff_t rows, std::ptrdiff_t cols,
                         std::string_view meaning) {
  if (got_rows == rows && got_cols == cols) return;
  std::string msg;
  msg.append(where).append(": ").append(name).append(" is ");
  msg.append(std::to_string(got_rows)).append(" x ").append(std::to_string(got_cols));
  msg.append(", must be ").append(std::to_string(rows)).append(" x ").append(std::to_string(cols));
  if (!meaning.empty()) msg.append(" (").append(meaning).append(")");
  throw std::invalid_argument(msg);
}

/// @brief require_dims() for a matrix argument m (anything with rows() and cols()).
template <class M>
void require_shape(std::string_view where, std::string_view name, const M& m, std::ptrdiff_t rows,
                   std::ptrdiff_t cols, std::string_view meaning) {
  require_dims(where, name, m.rows(), m.cols(), rows, cols, meaning);
}

/// @brief Checks that m is one column of at least one row, else throws
/// `"<where>: <name> is R x C, must be a non-empty column (d x 1)"`.
template <class M>
void require_column(std::string_view where, std::string_view name, const M& m) {
  if (m.cols() == 1 && m.rows() > 0) return;
  std::string msg;
  msg.append(where).append(": ").append(name).append(" is ").append(std::to_string(m.rows()));
  msg.append(" x ").append(std::to_string(m.cols())).append(", must be a non-empty column (d x 1)");
  throw std::invalid_argument(msg);
}

/// @brief Checks that a value is finite (not NaN, not infinite).
template <class V>
void require_finite(std::string_view where, std::string_view name, V value) {
  if (!std::isfinite(static_cast<double>(value))) throw_invalid(where, name, value, "must be finite");
}

/// @brief Checks lo < value <= hi (open below, closed above), finite.
template <class V>
void require_in_open_closed(std::string_view where, std::string_view name, V value, V lo, V hi) {
  if (!(value > lo && value <= hi)) {
    throw_invalid(where, name, value,
                  "must lie in (" + detail::format_value(lo) + ", " + detail::format_value(hi) + "]");
  }
}

/// @brief Checks lo <= value <= hi, finite.
template <class V>
void require_in_closed(std::string_view where, std::string_view name, V value, V lo, V hi) {
  if (!(value >= lo && value <= hi)) {
    throw_invalid(where, name, value,
                  "must lie in [" + detail::format_value(lo) + ", " + detail::format_value(hi) + "]");
  }
}

/// @brief Checks value > 0, finite.
template <class V>
void require_positive(std::string_view where, std::string_view name, V value) {
  if (!(value > V{0}) || !std::isfinite(static_cast<double>(value))) {
    throw_invalid(where, name, value, "must be positive and finite");
  }
}

}  // namespace lans
