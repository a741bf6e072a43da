// Checkpoints under storage faults, as SQLite tests its I/O: every file call of a save and of a load is
// made to fail in turn (ENOSPC, EIO, EROFS, EDQUOT, and a disk that stays full), or is the last before a
// crash. After each: the error names the operation, the file and the reason; the checkpoint on disk is
// the previous one or the new one, byte for byte, and loads; whatever the fault left behind is ignored
// by a load and removed by the next save; and a run resumed from it ends as the uninterrupted run does.
#include <doctest/doctest.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "checkpoint_fixture.hpp"
#include "lans/sac/checkpoint.hpp"
#include "lans/testing/fault_injection.hpp"

namespace fs = std::filesystem;
using namespace checkpoint_fixture;

namespace {

// In memory where the system offers it: the loops below make thousands of fsync calls, and what they
// test is the order of the calls, not the device.
fs::path scratch(const char* name) {
  const fs::path shm = "/dev/shm";
  const fs::path d =
      (fs::is_directory(shm) ? shm : fs::temp_directory_path()) / "lans_test_checkpoint_faults" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// An evaluation as metrics.csv prints it, without the wall time.
using metric_row = std::tuple<std::int64_t, std::int64_t, std::int64_t, std::int64_t, double, double, double,
                              double, double>;
std::vector<metric_row> rows(const std::vector<lans::sac::eval_record>& evals) {
  std::vector<metric_row> out;
  for (const auto& e : evals)
    out.emplace_back(e.env_frames, e.learning_frames, e.grad_steps, e.rollouts, e.return_mean, e.return_std,
                     e.critic_loss, e.actor_loss, e.alpha);
  return out;
}

// A run of the evicting configuration, saved after every rollout; the evaluations it produced.
struct run {
  tr_t tr{target(), target(), lans::no_noise{}, evicting(), 5};
  std::vector<lans::sac::eval_record> evals;
  void rollout() {
    for (const auto& e : tr.run_rollout()) evals.push_back(e);
  }
};

// The evaluations of a run resumed from the checkpoint in `dir` (as lans-train does it: the rows before
// the checkpoint come from `before`, the rest from the resumed run).
std::vector<metric_row> resumed_metrics(const fs::path& dir,
                                        const std::vector<lans::sac::eval_record>& before) {
  tr_t tr(target(), target(), lans::no_noise{}, evicting(), 99);
  lans::sac::load_checkpoint(dir, tr);
  std::vector<lans::sac::eval_record> evals(before.begin(), before.begin() + tr.evaluations());
  while (!tr.done()) {
    for (const auto& e : tr.run_rollout()) evals.push_back(e);
    lans::sac::save_checkpoint(dir, tr);
  }
  return rows(evals);
}

// The storage_op a faulty_file_system call name stands for.
lans::storage_op op_of(const std::string& call) {
  using lans::storage_op;
  const std::string c = call.substr(0, call.find(' '));
  if (c == "open") return storage_op::open;
  if (c == "read") return storage_op::read;
  if (c == "write") return storage_op::write;
  if (c == "seek") return storage_op::seek;
  if (c == "stat") return storage_op::stat;
  if (c == "fsync") return storage_op::fsync;
  if (c == "close") return storage_op::close;
  if (c == "rename") return storage_op::rename;
  if (c == "fsync-dir") return storage_op::fsync_directory;
  if (c == "remove") return storage_op::remove;
  if (c == "mkdir") return storage_op::create_directories;
  if (c == "list") return storage_op::list_directory;
  return storage_op::free_space;
}

// The message names the operation, a file of `dir` (or `dir`), and the system's reason.
void check_message(const lans::storage_error& e, const fs::path& dir, int err) {
  const std::string what = e.what();
  INFO("message: ", what);
  CHECK(what.find(std::string(lans::op_name(e.op()))) == 0);
  CHECK(what.find(e.path().string()) != std::string::npos);
  CHECK(e.path().string().rfind(dir.string(), 0) == 0);
  CHECK(what.find(std::strerror(err)) != std::string::npos);
  CHECK(e.code().value() == err);
}

// The files a load reads (state.bin and the segments it lists), with their bytes.
files loaded_files(const fs::path& dir) {
  files out;
  out["state.bin"] = lans::read_file(lans::sac::state_path(dir));
  for (const auto& e : lans::sac::read_segment_list(dir).live) {
    const fs::path p = lans::sac::segment_path(dir, e.number);
    out[p.filename().string()] = lans::read_file(p);
  }
  return out;
}

// Everything a checkpoint restores of `tr`, as bytes: its state records and its live rollouts.
std::string canonical(const tr_t& tr) {
  std::ostringstream os;
  lans::record_stream out(os);
  tr.save_state(out);
  for (std::size_t i = 0; i < tr.replay().size(); ++i)
    tr_t::replay_type::write_rollout(os, tr.replay().at(i),
                                     tr.replay().first_id() + static_cast<std::int64_t>(i));
  return os.str();
}

// A save's possible faults, as the loop tries them at each call.
struct fault {
  const char* name;
  int error;        // 0: a crash
  bool persistent;  // the disk stays full
};
constexpr fault kinds[] = {{"ENOSPC", ENOSPC, false}, {"EIO", EIO, false},         {"EROFS", EROFS, false},
                           {"EDQUOT", EDQUOT, false}, {"full disk", ENOSPC, true}, {"crash", 0, false}};

// Sets up the fault of kind `k` at call `n`.
void arm(const fault& k, std::int64_t n) {
  if (k.error == 0)
    lans::fault_injection().crash_after(n);
  else
    lans::fault_injection().fail(n, k.error, k.persistent);
}

// Calls of save_checkpoint<faulty>(dir, tr) from the files `before`, unfaulted.
std::int64_t calls_of_save(const fs::path& dir, const files& before, const tr_t& tr) {
  restore(dir, before);
  lans::fault_injection().clear();
  (void)lans::sac::save_checkpoint<lans::faulty_file_system>(dir, tr);
  return lans::fault_injection().calls;
}

}  // namespace

TEST_CASE("checkpoint faults: every call of a save fails or crashes in turn; the checkpoint survives each") {
  const fs::path dir = scratch("save") / "ck";
  // The uninterrupted run, saved after each rollout: the metrics every resumed run must reproduce.
  run ref;
  std::vector<files> after_save;  // after_save[k]: the directory once rollout k+1 was saved
  while (!ref.tr.done()) {
    ref.rollout();
    lans::sac::save_checkpoint(dir, ref.tr);
    after_save.push_back(snapshot(dir));
  }
  const auto expected = rows(ref.evals);
  REQUIRE(after_save.size() == 7);

  // Saves to fault: the first (an empty directory), one that evicts a whole segment, and a plain one.
  struct point {
    int rollouts;  // the save after this many rollouts
    const char* what;
  };
  int evicting_save = 0;
  for (int k = 1; k < 7 && evicting_save == 0; ++k)
    if (after_save[k].size() <= after_save[k - 1].size()) evicting_save = k + 1;
  REQUIRE(evicting_save > 0);  // the configuration evicts, so some save deletes a segment
  for (const point p :
       {point{1, "first save"}, point{evicting_save, "evicting save"}, point{3, "plain save"}}) {
    const std::string save_name = p.what;
    CAPTURE(save_name);
    // The trainer as it stood at that save, and the checkpoint of the saves before it (state.bin holds
    // the wall time, so the files are this trainer's own, not the reference's).
    fs::remove_all(dir);
    run at;
    for (int k = 1; k < p.rollouts; ++k) {
      at.rollout();
      lans::sac::save_checkpoint(dir, at.tr);
    }
    const files before = p.rollouts == 1 ? files{} : snapshot(dir);
    at.rollout();
    const std::int64_t calls = calls_of_save(dir, before, at.tr);
    const files after = snapshot(dir);
    restore(dir, before);
    (void)lans::sac::save_checkpoint(dir, at.tr);
    CHECK(snapshot(dir) == after);  // through the seam, unfaulted, the save is the real one
    CHECK(after.size() == after_save[static_cast<std::size_t>(p.rollouts - 1)].size());
    CHECK(calls > 8);
    const auto trail = lans::fault_injection().trail;

    // Resuming from either checkpoint reproduces the uninterrupted run (checked once per checkpoint; a
    // faulted save is then compared with these two byte for byte).
    if (!before.empty()) {
      restore(dir, before);
      CHECK(resumed_metrics(dir, ref.evals) == expected);
    }
    restore(dir, after);
    CHECK(resumed_metrics(dir, ref.evals) == expected);

    for (const fault& k : kinds) {
      for (std::int64_t n = 1; n <= calls; ++n) {
        const std::string fault_name = k.name;
        CAPTURE(fault_name);
        CAPTURE(n);
        CAPTURE(trail[static_cast<std::size_t>(n - 1)]);
        restore(dir, before);
        arm(k, n);
        std::optional<lans::sac::save_report> report;
        std::optional<lans::storage_error> error;
        try {
          report = lans::sac::save_checkpoint<lans::faulty_file_system>(dir, at.tr);
        } catch (const lans::storage_error& e) {
          error = e;
        }
        const bool crashed = lans::fault_injection().crashed;
        lans::fault_injection().clear();
        const std::string& call = trail[static_cast<std::size_t>(n - 1)];
        const bool harmless = call.rfind("close ", 0) == 0 && call.find("(read-only)") != std::string::npos;
        if (harmless && k.error != 0 && !k.persistent) {
          // Closing a file that was only read loses nothing: the save goes on and succeeds.
          CHECK_FALSE(error.has_value());
        } else if (k.error != 0) {
          // A failure is reported: thrown, or (a removal after the save was durable) as a leftover.
          REQUIRE((error.has_value() || (report && !report->leftovers.empty())));
          const lans::storage_error& e = error ? *error : report->leftovers.front();
          check_message(e, dir, k.error);
          if (!harmless) CHECK(e.op() == op_of(call));  // else a later call found the disk still full
          const std::string what = e.what();
          if (error && e.op() != lans::storage_op::fsync_directory)
            CHECK(what.find(before.empty()
                                ? "no checkpoint was written to " + dir.string() + " (it held none)"
                                : dir.string() + " still holds the previous checkpoint, intact") !=
                  std::string::npos);
          if (!error) CHECK(what.find("the next save removes it") != std::string::npos);
        } else {
          CHECK(crashed);
        }
        // On disk: the previous checkpoint or the new one, byte for byte, loadable; the previous one
        // whenever the save failed before the state file's rename.
        const bool renamed = report.has_value() || [&] {
          const std::string state_rename = "rename " + lans::sac::state_path(dir).string();
          for (std::int64_t c = 0; c < n; ++c)
            if (trail[static_cast<std::size_t>(c)].rfind(state_rename, 0) == 0)
              return c + 1 < n || k.error == 0;
          return false;
        }();
        if (before.empty() && !renamed) {
          CHECK_FALSE(lans::sac::checkpoint_exists(dir));
        } else {
          const files now = loaded_files(dir);
          CHECK(now == (renamed ? after : before));
          tr_t back(target(), target(), lans::no_noise{}, evicting(), 3);
          CHECK_NOTHROW(lans::sac::load_checkpoint(dir, back));
          CHECK(back.rollouts() == (renamed ? p.rollouts : p.rollouts - 1));
        }
        // The rerun's save of this trainer leaves a checkpoint of exactly this trainer, and nothing the
        // fault left behind survives it. (Its segment numbers may differ from the uninterrupted run's:
        // a directory without a state file numbers after any segment file left in it.)
        (void)lans::sac::save_checkpoint(dir, at.tr);
        std::vector<std::string> listed;
        for (const auto& [name, bytes] : loaded_files(dir)) listed.push_back(name);
        CHECK(names(dir) == listed);
        tr_t again(target(), target(), lans::no_noise{}, evicting(), 4);
        lans::sac::load_checkpoint(dir, again);
        CHECK(canonical(again) == canonical(at.tr));
      }
    }
  }
}

TEST_CASE("checkpoint faults: every call of a load fails in turn; the trainer and the files stay unchanged") {
  const fs::path dir = scratch("load") / "ck";
  run at;
  for (int k = 0; k < 5; ++k) {
    at.rollout();
    lans::sac::save_checkpoint(dir, at.tr);
  }
  REQUIRE(lans::sac::read_segment_list(dir).live.size() >= 2);  // the load reads several segments
  const files on_disk = snapshot(dir);
  const std::string want = canonical(at.tr);
  lans::fault_injection().clear();
  {
    tr_t probe(target(), target(), lans::no_noise{}, evicting(), 7);
    lans::sac::load_checkpoint<lans::faulty_file_system>(dir, probe);
    CHECK(canonical(probe) == want);
  }
  const std::int64_t calls = lans::fault_injection().calls;
  const auto trail = lans::fault_injection().trail;
  CHECK(calls > 10);
  for (const fault& k : kinds) {
    for (std::int64_t n = 1; n <= calls; ++n) {
      const std::string fault_name = k.name;
      const std::string& call = trail[static_cast<std::size_t>(n - 1)];
      CAPTURE(fault_name);
      CAPTURE(n);
      CAPTURE(call);
      tr_t tr(target(), target(), lans::no_noise{}, evicting(), 7);
      const std::string untouched = canonical(tr);
      arm(k, n);
      std::optional<lans::storage_error> error;
      try {
        lans::sac::load_checkpoint<lans::faulty_file_system>(dir, tr);
      } catch (const lans::storage_error& e) {
        error = e;
      }
      lans::fault_injection().clear();
      CHECK(snapshot(dir) == on_disk);                     // a load never writes
      const bool harmless = call.rfind("close ", 0) == 0;  // every file of a load is read-only
      if (harmless && k.error != 0) {
        CHECK_FALSE(error.has_value());
        CHECK(canonical(tr) == want);
        continue;
      }
      if (!error) {
        // A crash after the last call that matters: the load had everything it needed.
        CHECK(k.error == 0);
        CHECK(canonical(tr) == want);
        continue;
      }
      if (k.error != 0) {
        check_message(*error, dir, k.error);
        CHECK(error->op() == op_of(call));
      }
      CHECK(canonical(tr) == untouched);  // all or nothing
      lans::sac::load_checkpoint(dir, tr);
      CHECK(canonical(tr) == want);
    }
  }
  // The agent alone, through the same seam.
  lans::fault_injection().clear();
  lans::sac::agent<quick> probe(lans::encoding_for<amdp_t>().layout(), 1, evicting());
  lans::sac::load_agent<lans::faulty_file_system>(dir, probe);
  const std::int64_t agent_calls = lans::fault_injection().calls;
  CHECK(agent_calls >= 3);
  for (std::int64_t n = 1; n <= agent_calls; ++n) {
    CAPTURE(n);
    lans::sac::agent<quick> a(lans::encoding_for<amdp_t>().layout(), 1, evicting());
    const auto params = a.actor().params();
    lans::fault_injection().fail(n, EIO);
    std::optional<lans::storage_error> error;
    try {
      lans::sac::load_agent<lans::faulty_file_system>(dir, a);
    } catch (const lans::storage_error& e) {
      error = e;
    }
    const bool close =
        lans::fault_injection().trail.back().rfind("close ", 0) == 0 && lans::fault_injection().calls == n;
    lans::fault_injection().clear();
    if (close) continue;  // the last call: closing what was read, which loses nothing
    REQUIRE(error.has_value());
    check_message(*error, dir, EIO);
    CHECK(a.actor().params() == params);
  }
}

TEST_CASE("checkpoint faults: the space a save needs is known before it, and a short disk is named") {
  const fs::path dir = scratch("space") / "ck";
  run r;
  for (int k = 0; k < 7; ++k) {
    r.rollout();
    const std::uint64_t needed = lans::sac::checkpoint_bytes_needed(dir, r.tr);
    const files before = fs::exists(dir) ? snapshot(dir) : files{};
    const auto report = lans::sac::save_checkpoint(dir, r.tr);
    CHECK(report.leftovers.empty());
    CHECK(report.bytes_written == needed);
    // What was written: the state file and the segment that is new.
    std::uint64_t written = fs::file_size(lans::sac::state_path(dir));
    for (const auto& [name, bytes] : snapshot(dir))
      if (name != "state.bin" && before.count(name) == 0) written += bytes.size();
    CHECK(written == needed);
  }
  lans::fault_injection().clear();
  lans::fault_injection().available = 1000;
  const auto space = lans::check_space<lans::faulty_file_system>(dir, 5000);
  lans::fault_injection().clear();
  CHECK_FALSE(space.enough());
  const std::string w = space.warning("the next checkpoint");
  CHECK(w == "1000 bytes are free in " + dir.string() + ", and the next checkpoint needs 5000");
  CHECK(lans::check_space(dir, 1).enough());
  lans::fault_injection().fail(1, EIO);
  CHECK_THROWS_AS((void)lans::check_space<lans::faulty_file_system>(dir, 1), lans::storage_error);
  lans::fault_injection().clear();
}
