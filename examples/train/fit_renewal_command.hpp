// `lans-train fit-renewal`: measures each sensor channel's renewal law from a log of timestamped
// readings (lans/logs/sensor_log.hpp, lans/renewal/fit.hpp) and writes the `--renewal` string that
// trains on it, so that "measure my sensors, then train on them" is two commands:
//
//   lans-train fit-renewal --log sensors.csv --period 0.01 --env async-halfcheetah --out renewal.txt
//   lans-train --env async-halfcheetah --renewal "$(cat renewal.txt)" --out runs/hc
//
// Bags are converted to the CSV first (scripts/lans-log2csv). Included by lans_train.cpp only.
#pragma once

#include <CLI/CLI.hpp>

#include <lans/env/channel_names.hpp>
#include <lans/logs/sensor_log.hpp>
#include <lans/renewal/fit.hpp>
#include <lans/renewal/from_string.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "task_amdp.hpp"

namespace lans_train {

/// @brief The options of `lans-train fit-renewal`.
struct fit_renewal_options {
  std::string log;                 ///< the CSV log
  std::string period;              ///< control period Δ in decimal seconds (read exactly)
  std::string start;               ///< t₀ in decimal seconds; empty: the grid of multiples of Δ
  std::string channels;            ///< mapping pattern=channel,…; empty: every log channel as itself
  std::string time_unit = "auto";  ///< auto (from the header) | s | ns
  std::string law = "best";        ///< best | bernoulli | gamma | empirical
  std::string env;                 ///< task whose channel names and `--renewal` parser to check against
  std::string out;                 ///< file for the `--renewal` string; empty: stdout only
  bool force = false;              ///< overwrite an existing `out`
};

/// @brief Registers the `fit-renewal` subcommand on `app`, filling `o`; returns it (test `parsed()`).
inline CLI::App* add_fit_renewal_command(CLI::App& app, fit_renewal_options& o) {
  auto* c = app.add_subcommand(
      "fit-renewal", "fit each sensor channel's renewal law from a log and write the --renewal string");
  c->add_option("--log", o.log, "CSV log: header channel,timestamp[,values...] (timestamp_ns: integer ns)")
      ->required();
  c->add_option("--period", o.period, "control period in seconds, e.g. 0.01")->required();
  c->add_option("--start", o.start,
                "start t0 in seconds (default: the multiple of the period before the first reading)");
  c->add_option("--channels", o.channels,
                "map log channels to AMDP channels, pattern=channel,... (glob * ?), e.g. imu=0,joint_*=1; "
                "a log channel no pattern matches is an error");
  c->add_option("--time-unit", o.time_unit, "timestamp unit: auto (from the header), s or ns");
  c->add_option(
      "--law", o.law,
      "law written: best (the lowest AIC; a law with fewer parameters within 2 of it is preferred), "
      "bernoulli, gamma or empirical");
  c->add_option(
      "--env", o.env,
      "check the string with this task's --renewal parser and name channel indices after its channels");
  c->add_option("--out", o.out,
                "write the --renewal string to this file (only when everything succeeded; an existing file "
                "is refused without --force)");
  c->add_flag("--force", o.force, "overwrite an existing --out file");
  return c;
}

// The CSV reader's options for --time-unit (auto: from the header, s or ns); throws naming a bad one.
inline lans::logs::csv_options csv_options_for(const std::string& time_unit) {
  lans::logs::csv_options copt;
  if (time_unit == "s") {
    copt.unit = lans::logs::time_unit::seconds;
  } else if (time_unit == "ns") {
    copt.unit = lans::logs::time_unit::nanoseconds;
  } else if (time_unit != "auto") {
    throw std::invalid_argument("--time-unit = " + time_unit + " must be auto, s or ns");
  }
  return copt;
}

namespace fit {

inline bool is_index(std::string_view s) {
  return !s.empty() && s.size() < 6 &&
         std::all_of(s.begin(), s.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
}

inline std::string p_text(const lans::renewal::goodness_of_fit& g) {
  if (!g.available) return "n/a";
  char b[48];
  std::snprintf(b, sizeof b, "%.3g (df %d)", g.p_value, g.df);
  return b;
}

// The task's channel names (the point mass's are its indices), read from its type without building it,
// or nullopt when no task was named. Throws std::invalid_argument for an unknown task.
inline std::optional<std::vector<std::string>> task_channels(const std::string& env) {
  if (env.empty()) return std::nullopt;
  return visit_task(env, [](auto entry) {
    const auto names = lans::channel_names_of<typename decltype(entry)::type::task_type>();
    return std::optional<std::vector<std::string>>(std::in_place, names.begin(), names.end());
  });
}

// Parses `spec` exactly as `lans-train --env env --renewal spec` does and returns the rate of each of
// `names` (the channels the log fitted) under it.
inline std::vector<double> parsed_rates(const std::string& env, const std::string& spec,
                                        const std::vector<std::string>& names) {
  // One fitted channel: one process for every channel, whatever the log called it.
  if (names.size() == 1) return {lans::renewal::from_string(spec).rate()};
  if (env.empty()) {
    // No task: the log's channels by name, through the parser every task's entries use.
    std::vector<double> r;
    for (const auto& p : lans::renewal::per_channel_from_string(spec, names)) r.push_back(p.rate());
    return r;
  }
  return visit_task(env, [&](auto entry) {
    using task_t = typename decltype(entry)::type::task_type;
    const auto own = lans::channel_names_of<task_t>();
    const auto processes = channel_processes<task_t>(spec);
    std::vector<double> r;
    for (const auto& n : names) {
      const int i = lans::channel_index(n, own);
      if (i < 0)
        throw std::invalid_argument("channel " + lans::quoted(n) + " is not a channel of " + env +
                                    "; its channels: " + lans::joined_names(own));
      r.push_back(processes[static_cast<std::size_t>(i)].rate());
    }
    return r;
  });
}

}  // namespace fit

/// @brief Runs `fit-renewal`: prints the per-channel table and ω, writes the `--renewal` string. Returns
/// 0, or 2 for a bad log or option (the error names the file and line; nothing is written).
inline int run_fit_renewal(const fit_renewal_options& o) {
  namespace r = lans::renewal;
  namespace lg = lans::logs;
  try {
    // Refused before any work, as replay-log refuses its outputs: a fit never replaces a file silently.
    if (!o.out.empty() && !o.force && std::filesystem::exists(o.out))
      throw std::invalid_argument("--out " + o.out + " exists; pass --force to overwrite it");
    const std::int64_t period = lg::period_to_ns(o.period);
    lg::csv_options copt = csv_options_for(o.time_unit);
    r::law_choice choice = r::law_choice::best;
    if (o.law == "empirical") {
      choice = r::law_choice::empirical;
    } else if (o.law == "gamma") {
      choice = r::law_choice::gamma;
    } else if (o.law == "bernoulli") {
      choice = r::law_choice::bernoulli;
    } else if (o.law != "best") {
      throw std::invalid_argument("--law = " + o.law + " must be best, bernoulli, gamma or empirical");
    }
    const auto task_names = fit::task_channels(o.env);

    lg::sensor_log log = lg::read_csv(o.log, copt);
    if (!o.channels.empty()) log = lg::map_channels(log, lg::parse_channel_map(o.channels));
    lg::check_period(log, period, "--period", o.period);
    const std::int64_t start =
        o.start.empty() ? lg::default_start_ns(log, period) : lg::seconds_to_ns(o.start, "--start");
    const auto steps = lg::to_steps(log, {period, start});

    // Channel names of the string: the log's (or the mapping's), indices resolved through the task.
    std::vector<std::string> names = log.channel_names();
    for (auto& n : names) {
      if (!fit::is_index(n)) continue;
      if (!task_names)
        throw std::invalid_argument("channel " + n +
                                    " is an index: pass --env TASK to name it after the task's channels, or "
                                    "map to names (e.g. imu=rootz)");
      const std::size_t i = std::stoul(n);
      if (i >= task_names->size())
        throw std::invalid_argument("channel index " + n + " is out of range: " + o.env + " has " +
                                    std::to_string(task_names->size()) + " channels");
      n = (*task_names)[i];
    }

    std::vector<r::fit_report> fits;
    std::vector<r::rate_estimate> rates;
    for (int c = 0; c < log.channel_count(); ++c) {
      const auto& s = steps[static_cast<std::size_t>(c)];
      if (s.intervals.size() < 2)
        throw std::invalid_argument(log.source() + ": channel \"" +
                                    log.channel_names()[static_cast<std::size_t>(c)] + "\" is read at " +
                                    std::to_string(s.read_steps.size()) +
                                    " step(s); the fit needs at least 3 (2 intervals)");
      fits.push_back(r::fit(s.intervals));
      rates.push_back(fits.back().rate);
    }
    const r::rate_estimate omega = r::omega_of(rates);

    std::string spec;
    std::vector<double> expected;
    for (std::size_t c = 0; c < fits.size(); ++c) {
      const std::string p = r::to_spec(fits[c], choice);
      if (fits.size() == 1) {
        spec = p;
      } else {
        spec += (c > 0 ? ";" : "");
        spec += names[c] + "=" + p;
      }
      expected.push_back(r::from_string(p).rate());
    }
    // The string read back the way lans-train reads it must give the fitted rates.
    const std::vector<double> got = fit::parsed_rates(o.env, spec, names);
    for (std::size_t c = 0; c < got.size(); ++c) {
      if (std::abs(got[c] - expected[c]) > 1e-12 * expected[c])
        throw std::runtime_error("the --renewal string does not read back to the fitted rate of " + names[c]);
    }

    std::printf("fit-renewal: %s, period %s s, start %s s, %d channel(s), %zu readings\n", o.log.c_str(),
                lg::format_seconds(period).c_str(), lg::format_seconds(start).c_str(), log.channel_count(),
                log.size());
    std::printf("%-16s %9s %9s %7s %9s %8s %-19s %8s %6s %s\n", "channel", "readings", "collapsed", "before",
                "intervals", "lambda", "95% CI", "lag-1 r", "SE", "renewal");
    for (std::size_t c = 0; c < fits.size(); ++c) {
      const auto& f = fits[c];
      const auto& s = steps[c];
      char ci[40];
      std::snprintf(ci, sizeof ci, "[%.5f, %.5f]", f.rate.low, f.rate.high);
      std::printf("%-16s %9zu %9zu %7zu %9zu %8.5f %-19s %+8.4f %6.4f %s\n", names[c].c_str(), s.readings,
                  s.collapsed, s.before_start, f.n, f.rate.value, ci, f.renewal.lag1, f.renewal.se,
                  !f.renewal.available ? "n/a"
                  : f.renewal.flagged  ? "NOT independent (|r| > 3 SE)"
                                       : "ok");
    }
    std::printf("\n%-16s %-22s %12s %12s %-16s %s\n", "channel", "law", "log-lik", "AIC", "GoF p",
                "parameters");
    for (std::size_t c = 0; c < fits.size(); ++c) {
      const auto& f = fits[c];
      std::printf("%-16s %-22s %12.2f %12.2f %-16s p %.5f [%.5f, %.5f] (geometric intervals)\n",
                  names[c].c_str(), "bernoulli", f.bernoulli.log_likelihood, f.bernoulli.aic,
                  fit::p_text(f.bernoulli.gof).c_str(), f.bernoulli.p, f.rate.low, f.rate.high);
      std::printf(
          "%-16s %-22s %12.2f %12.2f %-16s support 1..%d, %d parameters (GoF: first half vs second)\n",
          names[c].c_str(), "empirical", f.empirical.log_likelihood, f.empirical.aic,
          fit::p_text(f.empirical.gof).c_str(), f.max_interval, f.empirical.parameters);
      for (const auto* g : {&f.gamma_capped, &f.gamma_conditioned}) {
        const char* label = g->mode == r::truncation::cap ? "gamma (capped)" : "gamma (conditioned)";
        if (!g->applicable) {
          std::printf("%-16s %-22s not applicable: %s\n", names[c].c_str(), label, g->reason.c_str());
          continue;
        }
        std::printf(
            "%-16s %-22s %12.2f %12.2f %-16s shape %.4g (SE %.2g), scale %.4g (SE %.2g), cap %d%s%s\n",
            names[c].c_str(), label, g->log_likelihood, g->aic, fit::p_text(g->gof).c_str(), g->shape,
            g->shape_se, g->scale, g->scale_se, g->cap, g->note.empty() ? "" : "; ", g->note.c_str());
      }
      static constexpr const char* law_names[] = {"periodic", "bernoulli", "gamma", "empirical"};
      std::printf("%-16s chosen by AIC: %s%s\n", names[c].c_str(), law_names[static_cast<int>(f.chosen())],
                  choice == r::law_choice::best ? "" : " (not written: --law names another)");
    }
    std::printf("\nomega = %.5f [%.5f, %.5f] (mean of %zu channels' lambda; 95%%, channels independent)\n",
                omega.value, omega.low, omega.high, fits.size());
    if (task_names && fits.size() > 1) {
      std::string missing;
      for (const auto& n : *task_names)
        if (std::find(names.begin(), names.end(), n) == names.end())
          missing += (missing.empty() ? "" : ", ") + n;
      if (!missing.empty())
        std::printf("channels of %s not in the log keep the paper's gamma(1,1,4): %s\n", o.env.c_str(),
                    missing.c_str());
    }
    std::printf("checked: %s\n",
                o.env.empty() ? "each process parses back to its fitted rate (no --env)"
                              : ("lans-train --env " + o.env + " reads it back to the fitted rates").c_str());
    std::printf("--renewal '%s'\n", spec.c_str());
    if (!o.out.empty()) {
      // Written whole then renamed, so that a failure leaves no partial file.
      const std::filesystem::path out(o.out), tmp(o.out + ".tmp");
      {
        std::ofstream f(tmp);
        f << spec << "\n";
        if (!f) throw std::runtime_error("cannot write " + tmp.string());
      }
      std::filesystem::rename(tmp, out);
      std::printf("wrote %s\n", o.out.c_str());
    }
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "lans-train fit-renewal: %s\n", e.what());
    return 2;
  }
}

}  // namespace lans_train
