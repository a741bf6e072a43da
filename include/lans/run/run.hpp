/// @file run.hpp
/// @brief A training run's lifecycle as a library module: its configuration (`run_config.hpp`), its
/// directory (`run_directory.hpp`), driving it with checkpoints and clean stops (`train_run.hpp`,
/// `stop.hpp`), what it exits with (`exit_status.hpp`), what a saved run answers (`saved_run.hpp`) and
/// the projection of a full budget (`estimate.hpp`).
///
///     auto rc = lans::run::resolve_config<lans::sac::default_spec>({.file = "my.cfg", .sets =
///     {"lans_c=0.1"}}); lans::run::run_directory dir("runs/hc"); const auto plan = dir.plan(rc.text(),
///     rc.train.rollouts); lans::sac::trainer<Amdp, lans::any_noise> tr(amdp, amdp,
///     lans::make_noise(rc.noise), rc.train, rc.run.seed); lans::run::install_stop_handlers(); const auto out
///     = lans::run::train_in_directory(dir, plan, rc.text(), tr, {.time_limit_s = 3600}); return
///     lans::run::exit_code(lans::run::exit_status_of(out.status));
///
/// It sits on top of the include graph: nothing else in lans includes it.
#pragma once

#include "lans/run/estimate.hpp"
#include "lans/run/exit_status.hpp"
#include "lans/run/run_config.hpp"
#include "lans/run/run_directory.hpp"
#include "lans/run/saved_run.hpp"
#include "lans/run/stop.hpp"
#include "lans/run/train_run.hpp"
