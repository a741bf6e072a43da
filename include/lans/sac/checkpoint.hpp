/// @file checkpoint.hpp
/// @brief Incremental checkpoints of a training run in a directory: the small state in one file
/// written atomically, the replay in append-only segment files written once each; read back
/// transactionally, or the agent alone without the replay.
///
/// A checkpoint directory holds
///
///     state.bin          char[8] "LANSCKPT", u32 version (3), records TRNR (counters, loss sums, RNG
///                        states), AGNT (networks, optimisers, α), SEGS (the live segments), END
///     replay-<n>.seg     char[8] "LANSSEGM", u32 version (1), record SEGH (n, first rollout, count),
///                        one ROLL record per rollout, END
///
/// (records: core/record_io.hpp). A save writes the rollouts added since the previous save as one new
/// segment (temporary, fsync, rename, directory fsync), then state.bin the same way, and only then
/// deletes the segments it no longer lists (wholly evicted from the replay). SEGS lists, per live
/// segment, its number, first rollout, count, size and a digest of its records' checksums, so a
/// segment that is corrupt, missing, cut short or from elsewhere is refused naming the file. Segment
/// numbers are consecutive; files the state does not list are expected only below the first live one
/// (deletion interrupted) or as the next number (save interrupted before its state was durable): both
/// are ignored on load and removed by the next save. Any other file is refused as extra.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "lans/core/checksum.hpp"
#include "lans/core/record_io.hpp"
#include "lans/sac/agent.hpp"

namespace lans::sac {

/// @brief Version of the state file (3: a directory with segments; 2 was one file holding everything).
inline constexpr std::uint32_t checkpoint_version = 3;
/// @brief Version of the segment files.
inline constexpr std::uint32_t segment_version = 1;

/// @brief One live segment of a checkpoint, as the SEGS record lists it.
struct segment_info {
  std::uint64_t number = 0;  ///< the n of its file name, replay-n.seg
  std::int64_t first = 0;    ///< identity of its first rollout
  std::uint64_t count = 0;   ///< rollouts it holds
  std::uint64_t bytes = 0;   ///< file size
  std::uint64_t digest = 0;  ///< checksum64 of its records' checksums
  friend bool operator==(const segment_info&, const segment_info&) = default;  ///< field-wise
};

/// @brief The SEGS record: which segments hold the replay.
struct segment_list {
  std::int64_t capacity = 0;       ///< replay capacity in frames
  std::int64_t first_live = 0;     ///< identity of the replay's oldest rollout
  std::int64_t next_id = 0;        ///< identity of the next rollout to be added
  std::uint64_t next_number = 0;   ///< number of the next segment to be written
  std::vector<segment_info> live;  ///< oldest first, consecutive numbers
};

/// @brief The state file inside a checkpoint directory.
[[nodiscard]] inline std::filesystem::path state_path(const std::filesystem::path& dir) {
  return dir / "state.bin";
}
/// @brief The file of segment `n` inside a checkpoint directory.
[[nodiscard]] inline std::filesystem::path segment_path(const std::filesystem::path& dir, std::uint64_t n) {
  char name[40];
  std::snprintf(name, sizeof name, "replay-%06llu.seg", static_cast<unsigned long long>(n));
  return dir / name;
}
/// @brief True when `dir` holds a checkpoint (its state file exists).
[[nodiscard]] inline bool checkpoint_exists(const std::filesystem::path& dir) {
  return std::filesystem::exists(state_path(dir));
}

namespace detail {

inline constexpr std::array<char, 8> checkpoint_magic = {'L', 'A', 'N', 'S', 'C', 'K', 'P', 'T'};
inline constexpr std::array<char, 8> segment_magic = {'L', 'A', 'N', 'S', 'S', 'E', 'G', 'M'};
// Bytes of one SEGS entry and of the SEGS header.
inline constexpr std::uint64_t segs_head = 32, segs_entry = 40;

inline std::ifstream open_lans_file(const std::filesystem::path& path, const std::array<char, 8>& magic,
                                    std::uint32_t version, const char* kind) {
  const std::string where = path.string();
  std::ifstream is(path, std::ios::binary);
  if (!is) throw record_error(where + ": cannot be opened");
  std::array<char, 8> m{};
  std::uint32_t v = 0;
  is.read(m.data(), m.size());
  is.read(reinterpret_cast<char*>(&v), sizeof v);
  if (!is) throw record_error(where + ": truncated (shorter than its header)");
  if (m == checkpoint_magic && magic == checkpoint_magic && v == 2) {
    throw record_error(where +
                       ": a version-2 checkpoint (one file, FNV-1a checksums) of an earlier lans; this "
                       "build reads version " +
                       std::to_string(version) +
                       " checkpoint directories: "
                       "retrain, or resume it with the lans version that wrote it");
  }
  if (m != magic) throw record_error(where + ": bad magic: not a lans " + kind);
  if (v != version) {
    throw record_error(where + ": " + kind + " version " + std::to_string(v) + "; this build reads version " +
                       std::to_string(version));
  }
  return is;
}

// Prefixes an error with the file it came from; keeps record_error for the caller's exit status.
template <class F>
void naming_file(const std::filesystem::path& path, F&& f) {
  try {
    f();
  } catch (const record_error& e) {
    const std::string msg = e.what();
    if (msg.find(path.string()) != std::string::npos) throw;
    throw record_error("checkpoint " + path.string() + ": " + msg);
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    if (msg.find(path.string()) != std::string::npos) throw record_error(msg);
    throw record_error("checkpoint " + path.string() + ": " + msg);
  }
}

// Verifies the record layout of state.bin (TRNR, AGNT, SEGS, END, nothing after) and returns the
// stream positioned at TRNR and the SEGS payload; checksums of TRNR and AGNT are verified as the
// trainer reads them.
inline std::ifstream open_state(const std::filesystem::path& path, std::string* segs) {
  std::ifstream is = open_lans_file(path, checkpoint_magic, checkpoint_version, "checkpoint state");
  const std::string where = path.string();
  const auto start = is.tellg();
  const std::uint64_t file_size = std::filesystem::file_size(path);
  std::uint64_t offset = static_cast<std::uint64_t>(start);
  for (const char* tag : {"TRNR", "AGNT", "SEGS", "END "}) {
    const record_header h = read_record_header(is, where);
    if (tag_string(h.tag) != tag)
      throw record_error(where + ": expected record " + tag + ", found " + tag_string(h.tag));
    offset += 16;
    if (h.size > file_size || offset + h.size + 8 > file_size) {
      throw record_error(where + ": truncated: record " + std::string(tag) + " announces " +
                         std::to_string(h.size) + " bytes, the file ends " +
                         std::to_string(file_size - std::min(file_size, offset)) + " bytes later");
    }
    offset += h.size + 8;
    if (segs != nullptr && h.tag == make_tag("SEGS")) {
      if (h.version != 1)
        throw record_error(where + ": record SEGS has version " + std::to_string(h.version) +
                           "; this build reads version 1");
      *segs = read_record_payload(is, h, where, file_size);
    } else {
      skip_record(is, h, where);
    }
  }
  if (offset != file_size)
    throw record_error(where + ": " + std::to_string(file_size - offset) +
                       " trailing bytes after the END record");
  is.seekg(start);
  return is;
}

inline segment_list parse_segs(const std::string& p, const std::string& where) {
  segment_list s;
  if (p.size() < segs_head || (p.size() - segs_head) % segs_entry != 0)
    throw record_error(where + ": record SEGS has " + std::to_string(p.size()) + " bytes, not a whole list");
  std::memcpy(&s.capacity, p.data(), 8);
  std::memcpy(&s.first_live, p.data() + 8, 8);
  std::memcpy(&s.next_id, p.data() + 16, 8);
  std::memcpy(&s.next_number, p.data() + 24, 8);
  const std::uint64_t n = (p.size() - segs_head) / segs_entry;
  s.live.resize(n);
  for (std::uint64_t k = 0; k < n; ++k) {
    auto& e = s.live[k];
    const char* q = p.data() + segs_head + k * segs_entry;
    std::memcpy(&e.number, q, 8);
    std::memcpy(&e.first, q + 8, 8);
    std::memcpy(&e.count, q + 16, 8);
    std::memcpy(&e.bytes, q + 24, 8);
    std::memcpy(&e.digest, q + 32, 8);
  }
  // The invariants save_checkpoint keeps; anything else is a corrupt or forged list.
  const auto bad = [&](const std::string& what) { throw record_error(where + ": record SEGS: " + what); };
  if (s.capacity < 1 || s.first_live < 0 || s.next_id < s.first_live) bad("corrupt header");
  std::int64_t expect = n ? s.live.front().first : s.first_live;
  for (std::uint64_t k = 0; k < n; ++k) {
    const auto& e = s.live[k];
    if (e.count < 1 || e.count > (std::uint64_t{1} << 32) || e.first != expect ||
        (k > 0 && e.number != s.live[k - 1].number + 1) || e.number >= s.next_number)
      bad("segment " + std::to_string(k) + " does not continue the list");
    expect = e.first + static_cast<std::int64_t>(e.count);
  }
  if (n > 0 && (s.live.front().first > s.first_live ||
                s.live.front().first + static_cast<std::int64_t>(s.live.front().count) <= s.first_live))
    bad("the first segment does not hold the oldest live rollout");
  if (expect != s.next_id)
    bad("the segments end at rollout " + std::to_string(expect) + ", not " + std::to_string(s.next_id));
  return s;
}

inline std::string format_segs(const segment_list& s) {
  std::string p(segs_head + segs_entry * s.live.size(), '\0');
  std::memcpy(p.data(), &s.capacity, 8);
  std::memcpy(p.data() + 8, &s.first_live, 8);
  std::memcpy(p.data() + 16, &s.next_id, 8);
  std::memcpy(p.data() + 24, &s.next_number, 8);
  for (std::size_t k = 0; k < s.live.size(); ++k) {
    char* q = p.data() + segs_head + k * segs_entry;
    const auto& e = s.live[k];
    std::memcpy(q, &e.number, 8);
    std::memcpy(q + 8, &e.first, 8);
    std::memcpy(q + 16, &e.count, 8);
    std::memcpy(q + 24, &e.bytes, 8);
    std::memcpy(q + 32, &e.digest, 8);
  }
  return p;
}

// The segment number of a file name replay-<digits>.seg, if it is one.
inline std::optional<std::uint64_t> segment_number(const std::string& name) {
  constexpr std::string_view pre = "replay-", suf = ".seg";
  if (name.size() <= pre.size() + suf.size() || name.compare(0, pre.size(), pre) != 0 ||
      name.compare(name.size() - suf.size(), suf.size(), suf) != 0)
    return std::nullopt;
  std::uint64_t n = 0;
  const std::string digits = name.substr(pre.size(), name.size() - pre.size() - suf.size());
  if (digits.size() > 18) return std::nullopt;
  for (char c : digits) {
    if (c < '0' || c > '9') return std::nullopt;
    n = n * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return n;
}

// Reads the live rollouts of segment `e` (those from `first_live` on) into `out`, verifying its header,
// every record, its size and its digest.
template <class Replay>
void read_segment(const std::filesystem::path& dir, const segment_info& e, std::int64_t first_live,
                  std::deque<typename Replay::rollout_type>& out) {
  const std::filesystem::path path = segment_path(dir, e.number);
  const std::string where = path.string();
  if (!std::filesystem::exists(path))
    throw record_error(
        where + ": missing: state.bin lists this segment (rollouts " + std::to_string(e.first) + "–" +
        std::to_string(e.first + static_cast<std::int64_t>(e.count) - 1) + ") but the file is gone");
  const std::uint64_t size = std::filesystem::file_size(path);
  if (size != e.bytes)
    throw record_error(where + ": " + std::to_string(size) + " bytes, state.bin lists " +
                       std::to_string(e.bytes) +
                       (size < e.bytes ? " (truncated)" : " (extended or replaced)"));
  std::ifstream is = open_lans_file(path, segment_magic, segment_version, "replay segment");
  const std::string h = read_record(is, make_tag("SEGH"), 1, where);
  std::uint64_t number = 0, count = 0;
  std::int64_t first = 0;
  if (h.size() != 24)
    throw record_error(where + ": record SEGH has " + std::to_string(h.size()) + " bytes, expected 24");
  std::memcpy(&number, h.data(), 8);
  std::memcpy(&first, h.data() + 8, 8);
  std::memcpy(&count, h.data() + 16, 8);
  if (number != e.number || first != e.first || count != e.count)
    throw record_error(where + ": holds segment " + std::to_string(number) + " (rollouts from " +
                       std::to_string(first) + ", " + std::to_string(count) + "), state.bin lists segment " +
                       std::to_string(e.number) + " (from " + std::to_string(e.first) + ", " +
                       std::to_string(e.count) + ")");
  lans::detail::checksum64 digest;
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::int64_t id = first + static_cast<std::int64_t>(k);
    std::uint64_t sum = 0;
    if (id < first_live) {
      // Evicted from the replay: only its stored checksum enters the digest.
      const record_header rh = read_record_header(is, where);
      if (rh.tag != make_tag("ROLL"))
        throw record_error(where + ": expected record ROLL, found " + tag_string(rh.tag));
      sum = skip_record(is, rh, where);
    } else {
      out.push_back(Replay::read_rollout(is, id, where, &sum));
    }
    digest.add(&sum, sizeof sum);
  }
  read_record(is, make_tag("END "), 0, where);
  if (digest.value() != e.digest)
    throw record_error(where +
                       ": its records differ from those state.bin lists (digest mismatch: a segment of "
                       "another checkpoint?)");
}

}  // namespace detail

/// @brief Reads the SEGS list of the checkpoint in `dir`; throws `record_error` naming state.bin.
[[nodiscard]] inline segment_list read_segment_list(const std::filesystem::path& dir) {
  std::string p;
  detail::naming_file(state_path(dir), [&] { (void)detail::open_state(state_path(dir), &p); });
  return detail::parse_segs(p, state_path(dir).string());
}

/// @brief Writes `tr`'s state to the checkpoint directory `dir` (created if needed), incrementally:
/// only the rollouts added since the checkpoint already in `dir` go to disk, as one new segment.
///
/// `Trainer` provides `save_state(std::ostream&)` (TRNR and AGNT records), `replay()` and
/// `replay_type` (a `sequence_replay`). A crash at any moment leaves the previous checkpoint or this
/// one. The checkpoint already in `dir` must be of the same run (as `lans-train` ensures); one that
/// cannot be read, or whose rollouts do not precede `tr`'s, is replaced by a complete new one.
template <class Trainer>
void save_checkpoint(const std::filesystem::path& dir, const Trainer& tr) {
  namespace fs = std::filesystem;
  using replay_t = typename Trainer::replay_type;
  const replay_t& rep = tr.replay();
  fs::create_directories(dir);
  std::optional<segment_list> prev;
  if (checkpoint_exists(dir)) {
    try {
      prev = read_segment_list(dir);
    } catch (const record_error&) {
      prev.reset();  // unreadable: write a complete checkpoint
    }
  }
  // Reuse the previous segments only if they continue into this replay: they must end at or before
  // its next rollout, and the first one still needed must start at or before its oldest.
  segment_list next;
  next.capacity = rep.capacity();
  next.first_live = rep.first_id();
  next.next_id = rep.next_id();
  std::int64_t persisted = rep.first_id();
  if (prev && prev->next_id <= rep.next_id() && prev->capacity == rep.capacity()) {
    std::vector<segment_info> keep;
    for (const auto& e : prev->live)
      if (e.first + static_cast<std::int64_t>(e.count) > rep.first_id()) keep.push_back(e);
    if ((keep.empty() && prev->next_id <= rep.first_id()) ||
        (!keep.empty() && keep.front().first <= rep.first_id())) {
      next.live = std::move(keep);
      persisted = std::max(prev->next_id, rep.first_id());
    }
  }
  next.next_number = prev ? prev->next_number : 0;
  if (!prev) {
    // Number after every segment file present, so that no listed name is ever reused.
    for (const auto& f : fs::directory_iterator(dir))
      if (const auto n = detail::segment_number(f.path().filename().string()))
        next.next_number = std::max(next.next_number, *n + 1);
  }
  if (persisted < rep.next_id()) {
    segment_info e;
    e.number = next.next_number++;
    e.first = persisted;
    e.count = static_cast<std::uint64_t>(rep.next_id() - persisted);
    const fs::path path = segment_path(dir, e.number);
    lans::detail::checksum64 digest;
    write_file_atomically(path, [&](std::ostream& os) {
      os.write(detail::segment_magic.data(), detail::segment_magic.size());
      os.write(reinterpret_cast<const char*>(&segment_version), sizeof segment_version);
      record_writer h(os, make_tag("SEGH"), 1, 24);
      h.add_value(e.number);
      h.add_value(e.first);
      h.add_value(e.count);
      h.finish();
      for (std::int64_t id = e.first; id < rep.next_id(); ++id) {
        const std::uint64_t sum =
            replay_t::write_rollout(os, rep.at(static_cast<std::size_t>(id - rep.first_id())), id);
        digest.add(&sum, sizeof sum);
      }
      write_record(os, make_tag("END "), 0, {});
    });
    e.bytes = fs::file_size(path);
    e.digest = digest.value();
    next.live.push_back(e);
  }
  write_file_atomically(state_path(dir), [&](std::ostream& os) {
    os.write(detail::checkpoint_magic.data(), detail::checkpoint_magic.size());
    os.write(reinterpret_cast<const char*>(&checkpoint_version), sizeof checkpoint_version);
    tr.save_state(os);
    write_record(os, make_tag("SEGS"), 1, detail::format_segs(next));
    write_record(os, make_tag("END "), 0, {});
  });
  // The new state is durable: segments it does not list (evicted, or left by an interrupted save)
  // and temporaries can go.
  std::vector<fs::path> garbage;
  for (const auto& f : fs::directory_iterator(dir)) {
    const std::string name = f.path().filename().string();
    const auto n = detail::segment_number(name);
    const bool listed =
        n && std::any_of(next.live.begin(), next.live.end(), [&](const auto& e) { return e.number == *n; });
    const bool temporary = name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0;
    if ((n && !listed) || temporary) garbage.push_back(f.path());
  }
  for (const auto& g : garbage) {
    std::error_code ec;
    fs::remove(g, ec);  // best effort: a leftover is removed by the next save
  }
}

/// @brief Restores `tr` from the checkpoint directory `dir`; throws `record_error` naming the file and
/// what is wrong (state or segment missing, truncated, corrupt, of another version or shape, an extra
/// file), and then leaves `tr` and every file unchanged.
///
/// `Trainer` provides `replay_type` and `load_state(std::istream&, replay_type&&)`, which reads TRNR
/// and AGNT and commits them with the replay only if everything is valid.
template <class Trainer>
void load_checkpoint(const std::filesystem::path& dir, Trainer& tr) {
  namespace fs = std::filesystem;
  using replay_t = typename Trainer::replay_type;
  const fs::path sp = state_path(dir);
  std::string segs;
  std::ifstream is;
  detail::naming_file(sp, [&] { is = detail::open_state(sp, &segs); });
  const segment_list list = [&] {
    segment_list l;
    detail::naming_file(sp, [&] { l = detail::parse_segs(segs, sp.string()); });
    return l;
  }();
  // Files the state does not list: only the two kinds a crash leaves behind are tolerated.
  const std::uint64_t lo = list.live.empty() ? list.next_number : list.live.front().number;
  for (const auto& f : fs::directory_iterator(dir)) {
    const std::string name = f.path().filename().string();
    if (name == "state.bin") continue;
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0) continue;  // an interrupted write
    const auto n = detail::segment_number(name);
    if (!n)
      throw record_error(
          f.path().string() +
          ": extra file in the checkpoint directory (not part of a lans checkpoint; move it elsewhere)");
    const bool listed = *n >= lo && *n < list.next_number;
    if (!listed && *n > list.next_number)
      throw record_error(f.path().string() + ": extra segment: state.bin lists segments " +
                         std::to_string(lo) + " to " + std::to_string(list.next_number) +
                         " (exclusive) and a save writes only the next "
                         "one, so no save of this checkpoint wrote this file; move it elsewhere");
  }
  std::deque<typename replay_t::rollout_type> rollouts;
  for (const auto& e : list.live) {
    const fs::path path = segment_path(dir, e.number);
    detail::naming_file(path, [&] { detail::read_segment<replay_t>(dir, e, list.first_live, rollouts); });
  }
  detail::naming_file(sp, [&] {
    if (static_cast<std::int64_t>(rollouts.size()) != list.next_id - list.first_live)
      throw record_error("the segments hold " + std::to_string(rollouts.size()) +
                         " live rollouts, the list " + std::to_string(list.next_id - list.first_live));
    replay_t rep(list.capacity);
    rep.restore(list.first_live, std::move(rollouts));
    tr.load_state(is, std::move(rep));
  });
}

/// @brief Loads only the agent (networks, optimisers, α) from the checkpoint directory `path` (or its
/// state file), never reading the replay: what evaluation and diagnostics of a trained policy need.
template <class Spec>
void load_agent(const std::filesystem::path& path, agent<Spec>& a) {
  const std::filesystem::path sp = std::filesystem::is_directory(path) ? state_path(path) : path;
  detail::naming_file(sp, [&] {
    std::ifstream is = detail::open_state(sp, nullptr);
    const std::string where = sp.string();
    const record_header h = read_record_header(is, where);
    skip_record(is, h, where);  // TRNR
    a.load(is);
  });
}

}  // namespace lans::sac
