/// @file checkpoint_format.hpp
/// @brief The files of a training checkpoint and their records: the state file's layout, the replay's
/// segment files, the SEGS index and its invariants, and the functions that write and verify each file
/// (sac/checkpoint.hpp saves and loads a whole checkpoint with them).
///
/// A checkpoint directory holds
///
///     state.bin          char[8] "LANSCKPT", u32 version (4), records TRNR (counters, loss sums, RNG
///                        states), AGNT (input layout, networks, optimisers, α), SEGS (the live
///                        segments), END
///     replay-<n>.seg     char[8] "LANSSEGM", u32 version (2), record SEGH (n, first rollout, count),
///                        one ROLL record per rollout, END
///
/// (records: core/record_io.hpp; every payload is the archive of one type's `serialize`,
/// core/archive.hpp, so that writing, reading and sizing a record run the same code). SEGS lists, per
/// live segment, its number, first rollout, count, size and a digest of its records' checksums, so a
/// segment that is corrupt, missing, cut short or from elsewhere is refused naming the file. The head of
/// AGNT is the policy's (policy/checkpoint_head.hpp), so that a policy is read without the trainer.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lans/core/archive.hpp"
#include "lans/core/checksum.hpp"
#include "lans/core/file_system.hpp"
#include "lans/core/record_io.hpp"
#include "lans/policy/checkpoint_head.hpp"

namespace lans::sac {

/// @brief Version of the state file (`lans::checkpoint_state_version`, policy/checkpoint_head.hpp, where
/// a policy reader finds it too).
inline constexpr std::uint32_t checkpoint_version = checkpoint_state_version;
/// @brief Version of the segment files (2: archived ROLL records).
inline constexpr std::uint32_t segment_version = 2;

/// @brief One live segment of a checkpoint, as the SEGS record lists it.
struct segment_info {
  std::uint64_t number = 0;  ///< the n of its file name, replay-n.seg
  std::int64_t first = 0;    ///< identity of its first rollout
  std::uint64_t count = 0;   ///< rollouts it holds
  std::uint64_t bytes = 0;   ///< file size
  std::uint64_t digest = 0;  ///< checksum64 of its records' checksums
  friend bool operator==(const segment_info&, const segment_info&) = default;  ///< field-wise
  /// @brief Its fields in the SEGS record.
  template <Archive Ar>
  void serialize(Ar& ar) {
    ar(field("number", number), field("first", first), field("count", count), field("bytes", bytes),
       field("digest", digest));
  }
};

/// @brief The SEGS record: which segments hold the replay.
struct segment_list {
  std::int64_t capacity = 0;       ///< replay capacity in frames
  std::int64_t first_live = 0;     ///< identity of the replay's oldest rollout
  std::int64_t next_id = 0;        ///< identity of the next rollout to be added
  std::uint64_t next_number = 0;   ///< number of the next segment to be written
  std::vector<segment_info> live;  ///< oldest first, consecutive numbers
  /// @brief Its fields, the SEGS record.
  template <Archive Ar>
  void serialize(Ar& ar) {
    ar(field("capacity", capacity), field("first_live", first_live), field("next_id", next_id),
       field("next_number", next_number), field("live", live));
  }
};

/// @brief The SEGH record at the head of a segment file: which rollouts it holds.
struct segment_header {
  std::uint64_t number = 0;  ///< the segment's number
  std::int64_t first = 0;    ///< identity of its first rollout
  std::uint64_t count = 0;   ///< rollouts it holds
  /// @brief Its fields.
  template <Archive Ar>
  void serialize(Ar& ar) {
    ar(field("number", number), field("first", first), field("count", count));
  }
};

/// @brief Versions of the index records (SEGS of state.bin, SEGH of a segment) and of END.
inline constexpr std::uint32_t segs_version = 2, segh_version = 2, end_version = 0;

/// @brief The state file inside a checkpoint directory.
[[nodiscard]] inline std::filesystem::path state_path(const std::filesystem::path& dir) {
  return checkpoint_state_path(dir);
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

inline constexpr file_magic checkpoint_magic = checkpoint_state_magic;
inline constexpr file_magic segment_magic = {'L', 'A', 'N', 'S', 'S', 'E', 'G', 'M'};

// A file of the checkpoint that is not there is damage to the checkpoint (record_error), not a failure
// of the device: refused before any open that would report it as one.
inline void require_file(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    throw record_error(path, "missing: the checkpoint's state file cannot be opened (no such file)");
}

// Checks the magic and version at the start of `f`, leaving its stream just past them.
template <FileSystem FS>
void check_lans_file(input_file<FS>& f, const file_magic& magic, std::uint32_t version, const char* kind) {
  try {
    check_file_header(f.stream(), magic, version, kind);
  } catch (const record_error& e) {
    throw record_error(f.path(), e.what());
  }
}

// Runs `f`, giving every error the file `path` when it names none: a record_error keeps its type (the
// caller's exit status), another runtime_error of the data becomes one; the file is the error's field,
// never looked for in its text.
template <class F>
void errors_name_file(const std::filesystem::path& path, F&& f) {
  try {
    f();
  } catch (const storage_error&) {
    throw;  // names its file and operation already, and must keep its type (a device, not the data, failed)
  } catch (const record_error& e) {
    if (!e.file().empty()) throw;
    throw record_error(path, e.what());
  } catch (const std::runtime_error& e) {
    throw record_error(path, e.what());
  }
}

// Verifies the record layout of state.bin (TRNR, AGNT, SEGS, END, nothing after), leaves the stream
// positioned at TRNR and reads SEGS into `segs`; checksums of TRNR and AGNT are verified as the trainer
// reads them. Errors name no file: the caller's errors_name_file adds it.
template <FileSystem FS>
void check_state(input_file<FS>& f, segment_list* segs) {
  check_lans_file(f, checkpoint_magic, checkpoint_version, "checkpoint state");
  std::istream& is = f.stream();
  const auto start = is.tellg();
  const std::uint64_t file_size = f.size();
  std::uint64_t offset = static_cast<std::uint64_t>(start);
  for (const char* tag : {"TRNR", "AGNT", "SEGS", "END "}) {
    const record_header h = read_record_header(is, "");
    if (tag_string(h.tag) != tag)
      throw record_error("expected record " + std::string(tag) + ", found " + tag_string(h.tag));
    if (h.size > file_size || offset + record_bytes(h.size) > file_size) {
      throw record_error("truncated: record " + std::string(tag) + " announces " + std::to_string(h.size) +
                         " bytes, the file ends " +
                         std::to_string(file_size - std::min(file_size, offset + record_header_bytes)) +
                         " bytes later");
    }
    offset += record_bytes(h.size);
    if (segs != nullptr && h.tag == make_tag("SEGS")) {
      if (h.version != segs_version)
        throw record_error("record SEGS has version " + std::to_string(h.version) +
                           "; this build reads version " + std::to_string(segs_version));
      from_archive_bytes(read_record_payload(is, h, "", file_size), "record SEGS", *segs);
    } else {
      skip_record(is, h, "");
    }
  }
  if (offset != file_size)
    throw record_error(std::to_string(file_size - offset) + " trailing bytes after the END record");
  is.seekg(start);
}

// The invariants save_checkpoint keeps of a SEGS list; anything else is a corrupt or forged list.
inline void check_segs(const segment_list& s) {
  const auto bad = [&](const std::string& what) { throw record_error("record SEGS: " + what); };
  const std::size_t n = s.live.size();
  if (s.capacity < 1 || s.first_live < 0 || s.next_id < s.first_live) bad("corrupt header");
  std::int64_t expect = n ? s.live.front().first : s.first_live;
  for (std::size_t k = 0; k < n; ++k) {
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
// every record, its size and its digest. Errors name no file: the caller's errors_name_file adds it.
template <class Replay, FileSystem FS>
void read_segment(const std::filesystem::path& dir, const segment_info& e, std::int64_t first_live,
                  std::deque<typename Replay::rollout_type>& out) {
  const std::filesystem::path path = segment_path(dir, e.number);
  if (!std::filesystem::exists(path))
    throw record_error("missing: state.bin lists this segment (rollouts " + std::to_string(e.first) + "–" +
                       std::to_string(e.first + static_cast<std::int64_t>(e.count) - 1) +
                       ") but the file is gone");
  input_file<FS> file(path);
  const std::uint64_t size = file.size();
  if (size != e.bytes)
    throw record_error(std::to_string(size) + " bytes, state.bin lists " + std::to_string(e.bytes) +
                       (size < e.bytes ? " (truncated)" : " (extended or replaced)"));
  check_lans_file(file, segment_magic, segment_version, "replay segment");
  std::istream& is = file.stream();
  segment_header h;
  read_archive_record(is, make_tag("SEGH"), segh_version, "", h);
  if (h.number != e.number || h.first != e.first || h.count != e.count)
    throw record_error("holds segment " + std::to_string(h.number) + " (rollouts from " +
                       std::to_string(h.first) + ", " + std::to_string(h.count) +
                       "), state.bin lists segment " + std::to_string(e.number) + " (from " +
                       std::to_string(e.first) + ", " + std::to_string(e.count) + ")");
  lans::detail::checksum64 digest;
  for (std::uint64_t k = 0; k < h.count; ++k) {
    const std::int64_t id = h.first + static_cast<std::int64_t>(k);
    std::uint64_t sum = 0;
    if (id < first_live) {
      // Evicted from the replay: only its stored checksum enters the digest.
      const record_header rh = read_record_header(is, "");
      if (rh.tag != make_tag("ROLL")) throw record_error("expected record ROLL, found " + tag_string(rh.tag));
      sum = skip_record(is, rh, "");
    } else {
      out.push_back(Replay::read_rollout(is, id, "", &sum));
    }
    digest.add(&sum, sizeof sum);
  }
  end_record end;
  read_archive_record(is, make_tag("END "), end_version, "", end);
  if (digest.value() != e.digest)
    throw record_error(
        "its records differ from those state.bin lists (digest mismatch: a segment of another checkpoint?)");
}

// The files of a save, written to `out` (a record_stream) or counted (a record_count): one function, so
// that the size a save needs is what it writes. A segment of the rollouts [h.first, h.first + h.count)
// of `rep`; returns the digest of its records' checksums.
template <RecordSink Sink, class Replay>
std::uint64_t write_segment(Sink& out, const segment_header& h, const Replay& rep) {
  out.file_header(segment_magic, segment_version);
  out(make_tag("SEGH"), segh_version, h);
  lans::detail::checksum64 digest;
  for (std::int64_t id = h.first; id < h.first + static_cast<std::int64_t>(h.count); ++id) {
    const auto& r = rep.at(static_cast<std::size_t>(id - rep.first_id()));
    const std::uint64_t sum =
        out(make_tag("ROLL"), Replay::rollout_record_version, typename Replay::rollout_record_view{id, &r});
    digest.add(&sum, sizeof sum);
  }
  out(make_tag("END "), end_version, end_record{});
  return digest.value();
}

// The state file: the trainer's records, the list of segments, END.
template <RecordSink Sink, class Trainer>
void write_state(Sink& out, const Trainer& tr, const segment_list& segs) {
  out.file_header(checkpoint_magic, checkpoint_version);
  tr.save_state(out);
  out(make_tag("SEGS"), segs_version, segs);
  out(make_tag("END "), end_version, end_record{});
}

}  // namespace detail

/// @brief Reads the SEGS list of the checkpoint in `dir`; throws `record_error` naming state.bin if it
/// is not a valid one, `storage_error` if it cannot be read.
template <FileSystem FS = posix_file_system>
[[nodiscard]] segment_list read_segment_list(const std::filesystem::path& dir) {
  segment_list s;
  detail::errors_name_file(state_path(dir), [&] {
    detail::require_file(state_path(dir));
    input_file<FS> f(state_path(dir));
    detail::check_state(f, &s);
    detail::check_segs(s);
  });
  return s;
}

}  // namespace lans::sac
