/// @file checkpoint.hpp
/// @brief Incremental checkpoints of a training run in a directory: the small state in one file
/// written atomically, the replay in append-only segment files written once each; read back
/// transactionally, or the agent alone without the replay. The files: sac/checkpoint_format.hpp.
///
/// A save writes the rollouts added since the previous save as one new segment (temporary, fsync,
/// rename, directory fsync), then state.bin the same way, and only then deletes the segments it no longer
/// lists (wholly evicted from the replay). Segment numbers are consecutive; files the state does not list
/// are expected only below the first live one (deletion interrupted) or as the next number (save
/// interrupted before its state was durable): both are ignored on load and removed by the next save. Any
/// other file is refused as extra.
///
/// Every file call goes through the `FileSystem` given as the first template parameter
/// (core/file_system.hpp; `posix_file_system` by default). A damaged or foreign checkpoint is a
/// `record_error`; a device that refuses an operation (full, failing, read-only, over quota) is a
/// `storage_error` naming the operation, the file, the reason and what became of the checkpoint.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "lans/core/archive.hpp"
#include "lans/core/file_system.hpp"
#include "lans/core/record_io.hpp"
#include "lans/sac/agent.hpp"
#include "lans/sac/checkpoint_format.hpp"

namespace lans::sac {

namespace detail {

// What a save of `rep` into `dir` keeps of the checkpoint there and what it adds: the new list and
// the identity of the first rollout the new segment holds (next.next_id when there is none).
struct save_plan {
  segment_list next;
  std::int64_t persisted = 0;
};

template <FileSystem FS, class Replay>
save_plan plan_save(const std::filesystem::path& dir, const Replay& rep) {
  std::optional<segment_list> prev;
  if (checkpoint_exists(dir)) {
    try {
      prev = read_segment_list<FS>(dir);
    } catch (const record_error&) {
      prev.reset();  // unreadable: write a complete checkpoint (a storage_error, though, stops the save)
    }
  }
  // Reuse the previous segments only if they continue into this replay: they must end at or before
  // its next rollout, and the first one still needed must start at or before its oldest.
  save_plan plan;
  segment_list& next = plan.next;
  next.capacity = rep.capacity();
  next.first_live = rep.first_id();
  next.next_id = rep.next_id();
  plan.persisted = rep.first_id();
  if (prev && prev->next_id <= rep.next_id() && prev->capacity == rep.capacity()) {
    std::vector<segment_info> keep;
    for (const auto& e : prev->live)
      if (e.first + static_cast<std::int64_t>(e.count) > rep.first_id()) keep.push_back(e);
    if ((keep.empty() && prev->next_id <= rep.first_id()) ||
        (!keep.empty() && keep.front().first <= rep.first_id())) {
      next.live = std::move(keep);
      plan.persisted = std::max(prev->next_id, rep.first_id());
    }
  }
  next.next_number = prev ? prev->next_number : 0;
  if (!prev && std::filesystem::is_directory(dir)) {
    // Number after every segment file present, so that no listed name is ever reused.
    for (const auto& name : list_directory<FS>(dir))
      if (const auto n = segment_number(name)) next.next_number = std::max(next.next_number, *n + 1);
  }
  return plan;
}

}  // namespace detail

/// @brief Bytes the next `save_checkpoint(dir, tr)` writes: the new segment and the new state file, each
/// of which exists beside the file it replaces until its rename; the free space it needs.
template <FileSystem FS = posix_file_system, class Trainer>
[[nodiscard]] std::uint64_t checkpoint_bytes_needed(const std::filesystem::path& dir, const Trainer& tr) {
  const auto& rep = tr.replay();
  detail::save_plan plan = detail::plan_save<FS>(dir, rep);
  record_count count;
  if (plan.persisted < rep.next_id()) {
    detail::write_segment(
        count, {0, plan.persisted, static_cast<std::uint64_t>(rep.next_id() - plan.persisted)}, rep);
    plan.next.live.emplace_back();  // its entry in the list: the fields' values do not change the size
  }
  detail::write_state(count, tr, plan.next);
  return count.bytes();
}

/// @brief What a completed `save_checkpoint` reports: bytes written, and the files it could not remove.
struct save_report {
  std::uint64_t bytes_written = 0;       ///< the new segment's and state file's bytes
  std::vector<storage_error> leftovers;  ///< failed removals of unlisted files (harmless: ignored on
                                         ///< load, retried by the next save), for the caller to report
};

/// @brief Writes `tr`'s state to the checkpoint directory `dir` (created if needed), incrementally:
/// only the rollouts added since the checkpoint already in `dir` go to disk, as one new segment.
///
/// `Trainer` provides `save_state(RecordSink&)` (TRNR and AGNT records), `replay()` and
/// `replay_type` (a `sequence_replay`). A crash at any moment leaves the previous checkpoint or this
/// one. The checkpoint already in `dir` must be of the same run (as `lans-train` ensures); one that
/// cannot be read, or whose rollouts do not precede `tr`'s, is replaced by a complete new one.
///
/// Every file operation goes through `FS`. A failure throws `storage_error` naming the operation, the
/// file and the system's reason, with what it means for the checkpoint: before the new state file's
/// rename, `dir` still holds the previous checkpoint, whole (a new segment it does not list is ignored
/// by a load and replaced by the next save); a failure of the last directory fsync leaves the new one.
template <FileSystem FS = posix_file_system, class Trainer>
save_report save_checkpoint(const std::filesystem::path& dir, const Trainer& tr) {
  namespace fs = std::filesystem;
  using replay_t = typename Trainer::replay_type;
  const replay_t& rep = tr.replay();
  const std::string unchanged =
      "nothing of this save took effect: " +
      (checkpoint_exists(dir) ? dir.string() + " still holds the previous checkpoint, intact"
                              : "no checkpoint was written to " + dir.string() + " (it held none)");
  save_report report;
  detail::save_plan plan;
  try {
    lans::create_directories<FS>(dir);
    plan = detail::plan_save<FS>(dir, rep);
  } catch (const storage_error& e) {
    throw e.with_context(unchanged);
  }
  segment_list& next = plan.next;
  if (plan.persisted < rep.next_id()) {
    segment_info e;
    e.number = next.next_number++;
    e.first = plan.persisted;
    e.count = static_cast<std::uint64_t>(rep.next_id() - plan.persisted);
    try {
      e.bytes = write_file_atomically<FS>(segment_path(dir, e.number), [&](std::ostream& os) {
        record_stream out(os);
        e.digest = detail::write_segment(out, {e.number, e.first, e.count}, rep);
      });
    } catch (const storage_error& err) {
      // Even a failed fsync of the directory leaves the previous state file, which does not list it.
      throw err.with_context(unchanged);
    }
    report.bytes_written += e.bytes;
    next.live.push_back(e);
  }
  try {
    report.bytes_written += write_file_atomically<FS>(state_path(dir), [&](std::ostream& os) {
      record_stream out(os);
      detail::write_state(out, tr, next);
    });
  } catch (const storage_error& err) {
    if (err.op() != storage_op::fsync_directory) throw err.with_context(unchanged);
    throw err.with_context("the new checkpoint is in " + dir.string() +
                           " unless the power fails before the device writes it");
  }
  // The new state is durable: segments it does not list (evicted, or left by an interrupted save)
  // and temporaries can go. A failure here loses nothing; it is reported, and the next save retries.
  const std::string harmless =
      "the checkpoint was saved; the file is ignored on load and the next save "
      "removes it";
  std::vector<std::string> names;
  try {
    names = list_directory<FS>(dir);
  } catch (const storage_error& err) {
    report.leftovers.push_back(err.with_context(harmless));
  }
  for (const auto& name : names) {
    const auto n = detail::segment_number(name);
    const bool listed =
        n && std::any_of(next.live.begin(), next.live.end(), [&](const auto& e) { return e.number == *n; });
    const bool temporary = name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0;
    if ((n && !listed) || temporary) {
      std::error_code ec;
      FS::remove(dir / name, ec);
      if (ec) report.leftovers.emplace_back(storage_op::remove, dir / name, ec, harmless);
    }
  }
  return report;
}

/// @brief Restores `tr` from the checkpoint directory `dir`; throws `record_error` naming the file and
/// what is wrong (state or segment missing, truncated, corrupt, of another version or shape, an extra
/// file), or `storage_error` naming the operation, the file and the system's reason when the device
/// fails, and then leaves `tr` and every file unchanged.
///
/// `Trainer` provides `replay_type` and `load_state(std::istream&, replay_type&&)`, which reads TRNR
/// and AGNT and commits them with the replay only if everything is valid.
template <FileSystem FS = posix_file_system, class Trainer>
void load_checkpoint(const std::filesystem::path& dir, Trainer& tr) {
  using replay_t = typename Trainer::replay_type;
  const std::filesystem::path sp = state_path(dir);
  segment_list list;
  std::optional<input_file<FS>> state;
  detail::errors_name_file(sp, [&] {
    detail::require_file(sp);
    state.emplace(sp);
    detail::check_state(*state, &list);
    detail::check_segs(list);
  });
  // Files the state does not list: only the two kinds a crash leaves behind are tolerated.
  const std::uint64_t lo = list.live.empty() ? list.next_number : list.live.front().number;
  for (const auto& name : list_directory<FS>(dir)) {
    const std::filesystem::path f = dir / name;
    if (name == "state.bin") continue;
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0) continue;  // an interrupted write
    const auto n = detail::segment_number(name);
    if (!n)
      throw record_error(
          f, "extra file in the checkpoint directory (not part of a lans checkpoint; move it elsewhere)");
    const bool listed = *n >= lo && *n < list.next_number;
    if (!listed && *n > list.next_number)
      throw record_error(f, "extra segment: state.bin lists segments " + std::to_string(lo) + " to " +
                                std::to_string(list.next_number) +
                                " (exclusive) and a save writes only the next "
                                "one, so no save of this checkpoint wrote this file; move it elsewhere");
  }
  std::deque<typename replay_t::rollout_type> rollouts;
  for (const auto& e : list.live) {
    const std::filesystem::path path = segment_path(dir, e.number);
    detail::errors_name_file(path,
                             [&] { detail::read_segment<replay_t, FS>(dir, e, list.first_live, rollouts); });
  }
  detail::errors_name_file(sp, [&] {
    if (static_cast<std::int64_t>(rollouts.size()) != list.next_id - list.first_live)
      throw record_error("the segments hold " + std::to_string(rollouts.size()) +
                         " live rollouts, the list " + std::to_string(list.next_id - list.first_live));
    replay_t rep(list.capacity);
    rep.restore(list.first_live, std::move(rollouts));
    tr.load_state(state->stream(), std::move(rep));
  });
}

/// @brief Loads only the agent (networks, optimisers, α) from the checkpoint directory `path` (or its
/// state file), never reading the replay: what evaluation and diagnostics of a trained policy need.
template <FileSystem FS = posix_file_system, class Spec>
void load_agent(const std::filesystem::path& path, agent<Spec>& a) {
  const std::filesystem::path sp = std::filesystem::is_directory(path) ? state_path(path) : path;
  detail::errors_name_file(sp, [&] {
    detail::require_file(sp);
    input_file<FS> f(sp);
    detail::check_state(f, nullptr);
    std::istream& is = f.stream();
    skip_record(is, read_record_header(is, ""), "");  // TRNR
    a.load(is);
  });
}

}  // namespace lans::sac
