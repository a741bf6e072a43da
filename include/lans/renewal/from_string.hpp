/// @file from_string.hpp
/// @brief Builds a renewal process from a short text, for choosing channel processes by name at run time,
/// and each channel's process from a `;`-separated list of such texts.
#pragma once

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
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

namespace detail {
inline std::string_view trim_blanks(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}
}  // namespace detail

/// @brief The process of each channel called `names[i]` from a run-time spec of `;`-separated entries,
/// each either a process for every channel (`from_string`'s text, e.g. `gamma(1,1,4)`) or
/// `channel=process` for one (e.g. `rootz=always`), the channel named or given by its index (`1=always`).
/// Later entries override earlier ones; a channel no entry reaches gets `gamma`, the paper's law.
/// Throws `std::invalid_argument` quoting the spec and naming an unknown channel with the known ones, or
/// a bad process.
[[nodiscard]] inline std::vector<any_process> per_channel_from_string(std::string_view spec,
                                                                      const std::vector<std::string>& names) {
  std::vector<any_process> out(names.size(), from_string("gamma"));
  const std::string whole(spec);
  std::string_view rest = spec;
  while (!rest.empty()) {
    const std::size_t semi = rest.find(';');
    const std::string_view entry = detail::trim_blanks(rest.substr(0, semi));
    rest = semi == std::string_view::npos ? std::string_view{} : rest.substr(semi + 1);
    if (entry.empty()) continue;
    const std::size_t eq = entry.find('=');
    if (eq == std::string_view::npos) {
      const any_process p = from_string(entry);
      for (auto& r : out) r = p;
      continue;
    }
    const std::string_view channel = detail::trim_blanks(entry.substr(0, eq));
    std::size_t i = 0;
    while (i < names.size() && names[i] != channel) ++i;
    if (i == names.size()) {
      std::size_t k = 0;
      const auto [end, ec] = std::from_chars(channel.data(), channel.data() + channel.size(), k);
      if (ec == std::errc{} && end == channel.data() + channel.size() && !channel.empty() && k < names.size())
        i = k;
    }
    if (i == names.size()) {
      std::string known;
      bool by_index = true;  // names that are their indices need no "(or their indices ...)"
      for (std::size_t k = 0; k < names.size(); ++k) {
        known.append(k ? ", " : "").append(names[k]);
        by_index = by_index && names[k] == std::to_string(k);
      }
      throw std::invalid_argument(
          "lans::renewal::per_channel_from_string: renewal spec \"" + whole + "\": channel \"" +
          std::string(channel) + "\" is unknown; the channels: " + known +
          (by_index ? std::string() : " (or their indices 0 to " + std::to_string(names.size() - 1) + ")"));
    }
    out[i] = from_string(detail::trim_blanks(entry.substr(eq + 1)));
  }
  return out;
}

/// @brief `per_channel_from_string` for the N channels of an AMDP, as the array `async_env` takes;
/// `names` has N entries (e.g. a task's `channel_names`, or the indices "0", "1", ... of a task without).
template <std::size_t N, class Names>
[[nodiscard]] std::array<any_process, N> per_channel_from_string(std::string_view spec, const Names& names) {
  std::vector<std::string> list;
  for (const auto& n : names) list.emplace_back(n);
  if (list.size() != N)
    throw std::invalid_argument("lans::renewal::per_channel_from_string: " + std::to_string(list.size()) +
                                " channel names for " + std::to_string(N) + " channels");
  const std::vector<any_process> v = per_channel_from_string(spec, list);
  return [&]<std::size_t... I>(std::index_sequence<I...>) { return std::array<any_process, N>{v[I]...}; }
  (std::make_index_sequence<N>{});
}

/// @brief The names "0", "1", ..., "N − 1": how channels of a task without names are called.
template <std::size_t N>
[[nodiscard]] std::array<std::string, N> index_names() {
  std::array<std::string, N> out;
  for (std::size_t i = 0; i < N; ++i) out[i] = std::to_string(i);
  return out;
}

}  // namespace lans::renewal
