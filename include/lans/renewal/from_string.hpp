/// @file from_string.hpp
/// @brief Builds a renewal process from a short text, for choosing channel processes by name at run time.
#pragma once

#include <cctype>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "lans/renewal/always.hpp"
#include "lans/renewal/any_process.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/empirical.hpp"
#include "lans/renewal/periodic.hpp"
#include "lans/renewal/thinned.hpp"

namespace lans::renewal {

namespace detail {

class spec_parser {
 public:
  explicit spec_parser(std::string_view text) : text_(text) {}

  any_process parse_all() {
    any_process p = parse_process();
    skip_space();
    if (pos_ != text_.size()) fail("unexpected text after the process");
    return p;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    throw std::invalid_argument("lans::renewal::from_string: renewal spec \"" + std::string(text_) +
                                "\": " + why + " (at offset " + std::to_string(pos_) +
                                "); expected always | bernoulli(rate) | periodic(k) | gamma | "
                                "gamma(shape,scale,cap) | gamma_conditioned(shape,scale,cap) | "
                                "empirical(p1,...,pK) | thinned(c,<spec>)");
  }
  void skip_space() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool accept(char c) {
    skip_space();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!accept(c)) fail(std::string("expected '") + c + "'");
  }
  std::string_view name() {
    skip_space();
    const std::size_t start = pos_;
    while (pos_ < text_.size() &&
           (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_'))
      ++pos_;
    if (start == pos_) fail("expected a process name");
    return text_.substr(start, pos_ - start);
  }
  double number() {
    skip_space();
    double v = 0.0;
    const char* begin = text_.data() + pos_;
    const char* end = text_.data() + text_.size();
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (ec != std::errc{} || ptr == begin) fail("expected a number");
    pos_ += static_cast<std::size_t>(ptr - begin);
    return v;
  }
  std::vector<double> numbers() {
    std::vector<double> v;
    expect('(');
    v.push_back(number());
    while (accept(',')) v.push_back(number());
    expect(')');
    return v;
  }
  int integer(double v, const char* what) {
    if (!(std::floor(v) == v) || std::abs(v) > 1e9) fail(std::string(what) + " must be an integer");
    return static_cast<int>(v);
  }

  any_process parse_process() {
    const std::size_t start = pos_;
    const std::string_view n = name();
    auto described = [&](auto process) {
      return any_process(std::move(process), std::string(text_.substr(start, pos_ - start)));
    };
    if (n == "always") return described(always{});
    if (n == "bernoulli") {
      const auto a = numbers();
      if (a.size() != 1) fail("bernoulli takes one argument (the rate)");
      return described(bernoulli(a[0]));
    }
    if (n == "periodic") {
      const auto a = numbers();
      if (a.size() != 1) fail("periodic takes one argument (the period)");
      return described(periodic(integer(a[0], "the period")));
    }
    if (n == "gamma" || n == "gamma_conditioned") {
      const truncation mode = n == "gamma" ? truncation::cap : truncation::condition;
      skip_space();
      if (pos_ >= text_.size() || text_[pos_] != '(') return described(discrete_gamma(1.0, 1.0, 4, mode));
      const auto a = numbers();
      if (a.size() != 3) fail("gamma takes three arguments (shape, scale, cap)");
      return described(discrete_gamma(a[0], a[1], integer(a[2], "the cap"), mode));
    }
    if (n == "empirical") return described(empirical(numbers()));
    if (n == "thinned") {
      expect('(');
      const double c = number();
      expect(',');
      any_process inner = parse_process();
      expect(')');
      return described(thinned<any_process>(std::move(inner), c));
    }
    pos_ = start;
    fail("unknown process \"" + std::string(n) + "\"");
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

}  // namespace detail

/// @brief Parses e.g. `"gamma(1,1,4)"`, `"bernoulli(0.5)"`, `"thinned(0.5,gamma)"`; throws
/// `std::invalid_argument` quoting the text for anything else (and for invalid parameters).
///
/// Grammar: `always` | `bernoulli(rate)` | `periodic(k)` | `gamma` (the paper's capped Gamma(1,1),
/// cap 4) | `gamma(shape,scale,cap)` | `gamma_conditioned(shape,scale,cap)` | `empirical(p1,…,pK)` |
/// `thinned(c,<spec>)`.
[[nodiscard]] inline any_process from_string(std::string_view text) {
  return detail::spec_parser(text).parse_all();
}

}  // namespace lans::renewal
