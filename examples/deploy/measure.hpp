// Parts (a) and (b) of the deploy session: the measurement, random actions driving the plant on the rig
// with every reading logged to CSV, and the fit of each channel's renewal law from that log
// (lans::renewal::fit) into the AMDP the policy is trained or evaluated on.
#pragma once

#include <lans/amdp/async_env.hpp>
#include <lans/core/random.hpp>
#include <lans/logs/sensor_log.hpp>
#include <lans/renewal/any_process.hpp>
#include <lans/renewal/fit.hpp>
#include <lans/renewal/from_string.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "plant.hpp"
#include "rig.hpp"

namespace deploy_example {

namespace fs = std::filesystem;

// (a) The measurement: `seconds` of random actions (drawn from `seed`), episodes of the setup's length,
// every reading logged to `out`/sensors.csv; returns the CSV.
template <class Setup>
fs::path measure(const Setup& setup, double seconds, std::uint64_t seed, const fs::path& out) {
  const std::int64_t period_ns = setup.period_ns;
  const int episode_steps = setup.episode_steps, nw = setup.name_width();
  const int ticks = static_cast<int>(std::llround(seconds * 1e9 / static_cast<double>(period_ns)));
  rig<Setup> r(setup, ticks, ticks / (episode_steps + 1) + 1, seed, nullptr);
  lans::rng g(seed + 1);
  std::printf("(a) measuring for %.0f s: the plant stepped every %lld ms, %lld ms after each tick; sensors\n",
              seconds, static_cast<long long>(period_ns / 1'000'000),
              static_cast<long long>(setup.plant_lag_ns / 1'000'000));
  for (const auto& s : setup.sensors)
    if (s.law) {
      std::printf("    %-*s %5.1f Hz on average: intervals drawn from %s (lambda %.4f per step)\n", nw,
                  s.name.c_str(), s.hz, s.law->description().c_str(), s.law->rate());
    } else if (s.blind_spells) {
      std::printf("    %-*s %5.0f Hz, blind from %.0f s to %.0f s of every %.0f s\n", nw, s.name.c_str(),
                  s.hz, dropout_from_s, dropout_from_s + dropout_len_s, dropout_cycle_s);
    } else {
      std::printf("    %-*s %5.0f Hz\n", nw, s.name.c_str(), s.hz);
    }
  std::fflush(stdout);
  r.run([&](int j, std::int64_t) {
    const int pos = j % (episode_steps + 1);
    typename rig<Setup>::slot_type::command c{j, j / (episode_steps + 1), {}};
    if (pos != 0)
      for (int k = 0; k < Setup::action_dim; ++k)
        c.action[static_cast<std::size_t>(k)] = lans::random::uniform(
            g, setup.random_low[static_cast<std::size_t>(k)], setup.random_high[static_cast<std::size_t>(k)]);
    r.post(c);
  });
  struct row {
    std::int64_t t;
    int channel;
    const std::array<double, Setup::width>* value;
  };
  std::vector<row> rows;
  for (int i = 0; i < Setup::n_channels; ++i)
    for (const auto& x : r.log()[static_cast<std::size_t>(i)]) rows.push_back({x.t, i, &x.value});
  std::stable_sort(rows.begin(), rows.end(), [](const row& a, const row& b) { return a.t < b.t; });
  fs::create_directories(out);
  const fs::path csv = out / "sensors.csv";
  std::ofstream f(csv);
  // One value column per coordinate of the widest channel; a narrower channel's are padded with nan
  // (what lans-train replay-log reads back).
  f << "channel,timestamp_ns";
  if (Setup::width == 1) {
    f << ",value";
  } else {
    for (int k = 0; k < Setup::width; ++k) f << ",v" << k;
  }
  f << "\n";
  char b[64];
  for (const auto& x : rows) {
    f << setup.sensors[static_cast<std::size_t>(x.channel)].name;
    std::snprintf(b, sizeof b, ",%lld", static_cast<long long>(x.t));
    f << b;
    const int dim = Setup::space_type::channel_dim(x.channel);
    for (int k = 0; k < Setup::width; ++k) {
      if (k < dim) {
        std::snprintf(b, sizeof b, ",%.17g", (*x.value)[static_cast<std::size_t>(k)]);
        f << b;
      } else {
        f << ",nan";
      }
    }
    f << "\n";
  }
  f.close();
  if (!f) throw std::runtime_error("cannot write " + csv.string());
  std::printf("    wrote %s: %zu readings\n", csv.string().c_str(), rows.size());
  return csv;
}

// The N processes of `laws` as the array async_env takes.
template <std::size_t N>
std::array<lans::renewal::any_process, N> to_array(const std::vector<lans::renewal::any_process>& laws) {
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return std::array<lans::renewal::any_process, N>{laws[I]...};
  }
  (std::make_index_sequence<N>{});
}

// A law's spec cut to the width of the fit table's last column.
inline std::string short_spec(const std::string& s) { return s.size() <= 34 ? s : s.substr(0, 31) + "..."; }

// (b) The laws of the log (`seconds` long), one process per channel, and the AMDP they make.
template <class Setup>
typename Setup::amdp_type fit_laws(const Setup& setup, const fs::path& csv, double seconds) {
  namespace r = lans::renewal;
  constexpr int n_channels = Setup::n_channels;
  const int nw = setup.name_width();
  const lans::logs::sensor_log log = lans::logs::read_csv(csv.string());
  const std::int64_t start = lans::logs::default_start_ns(log, setup.period_ns);
  std::printf("\n(b) renewal laws fitted from %s (period %s s):\n", csv.string().c_str(),
              lans::logs::format_seconds(setup.period_ns).c_str());
  std::printf("    %-*s %4s %8s %9s %9s %-28s %8s %-8s %s\n", nw, "chan", "Hz", "readings", "collapsed",
              "requested", "fitted lambda [95% CI]", "lag-1 r", "renewal", "law (chosen by AIC)");
  std::vector<lans::renewal::any_process> laws;
  std::vector<r::rate_estimate> rates;
  double requested_omega = 0;
  for (int i = 0; i < n_channels; ++i) {
    const auto& s = setup.sensors[static_cast<std::size_t>(i)];
    const int c = log.find(s.name);
    if (c < 0) throw std::runtime_error("the log has no reading of " + s.name);
    const auto steps = lans::logs::to_steps(log.times_ns(c), {setup.period_ns, start});
    if (steps.intervals.size() < 2)
      throw std::runtime_error("channel " + s.name + " was read at fewer than 3 steps: measure longer");
    const auto f = r::fit(steps.intervals);
    const std::string spec = r::to_spec(f);
    laws.push_back(r::from_string(spec));
    rates.push_back(f.rate);
    requested_omega += setup.requested_rate(s, seconds) / n_channels;
    char ci[40];
    std::snprintf(ci, sizeof ci, "%.4f [%.4f, %.4f]", f.rate.value, f.rate.low, f.rate.high);
    std::printf("    %-*s %4.0f %8zu %9zu %9.4f %-28s %+8.3f %-8s %s\n", nw, s.name.c_str(), s.hz,
                steps.readings, steps.collapsed, setup.requested_rate(s, seconds), ci, f.renewal.lag1,
                !f.renewal.available ? "n/a"
                : f.renewal.flagged  ? "flagged"
                                     : "ok",
                short_spec(spec).c_str());
  }
  const auto w = r::omega_of(rates);
  std::printf("    omega: requested %.4f, fitted %.4f [%.4f, %.4f]\n", requested_omega, w.value, w.low,
              w.high);
  if (setup.sensors.front().law) {
    std::printf(
        "    (requested: lambda of the run's law, which the threads draw their intervals from; renewal\n"
        "    flagged: |lag-1 r| > 3 SE, the intervals are not independent)\n");
  } else {
    std::printf(
        "    (requested: the share of steps the thread's rate and blind spells give; renewal flagged:\n"
        "    |lag-1 r| > 3 SE, the intervals are not independent, as a periodic sensor's are)\n");
  }
  // A stream cannot show a reading from before its start: the fitted AMDP starts its episodes
  // stationary (a channel may be unread at o_0), as the observer after a reset does (docs/deploy.md).
  return typename Setup::amdp_type(setup.make_plant(setup.episode_steps), to_array<n_channels>(laws),
                                   lans::async_options{lans::episode_start::stationary});
}

}  // namespace deploy_example
