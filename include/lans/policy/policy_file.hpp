/// @file policy_file.hpp
/// @brief A `saved_policy` in a file of its own, and a policy read from wherever one is: a policy file,
/// a training checkpoint's state file, a checkpoint directory or a `lans-train` run directory.
///
/// A policy file holds
///
///     char[8] "LANSPOLI", u32 version (1), record PLCY (saved_policy's fields: layout, action low,
///     action high, source, actor), END
///
/// (records: core/record_io.hpp, one checksum each). It is written atomically (temporary, fsync,
/// rename). A checkpoint's policy is the head of its AGNT record (policy/checkpoint_head.hpp), read
/// without the critics' use and without the replay: the checksum of the whole record is verified first.
#pragma once

#include <cstdint>
#include <filesystem>
#include <istream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lans/core/archive.hpp"
#include "lans/core/file_system.hpp"
#include "lans/core/record_io.hpp"
#include "lans/policy/checkpoint_head.hpp"
#include "lans/policy/saved_policy.hpp"

namespace lans {

/// @brief Magic of a policy file.
inline constexpr file_magic policy_file_magic = {'L', 'A', 'N', 'S', 'P', 'O', 'L', 'I'};
/// @brief Version of the policy file (1: PLCY, END). A file of another version is refused naming it.
inline constexpr std::uint32_t policy_file_version = 1;
/// @brief Tag of the record holding the policy.
inline constexpr record_tag policy_record_tag = make_tag("PLCY");

namespace detail {

// The AGNT head of a checkpoint read into a policy: the layout checked and the actor (with a scratch
// Adam state, read and dropped) sized from it before the actor's fields are read.
template <SavableActor Actor>
struct checkpoint_policy_reader {
  saved_policy<Actor> policy{input_layout::flat(2, 1)};
  template <Archive Ar>
  void serialize(Ar& ar) {
    input_layout layout;
    Actor actor(1, 1);
    nn::adam<typename Actor::scalar> opt(actor);
    agent_record_head(ar, layout, actor, opt, [&] {
      if constexpr (Ar::is_reading) {
        actor = actor_to_read<Actor>(ar, layout);
        opt = nn::adam<typename Actor::scalar>(actor);
      }
    });
    policy = saved_policy<Actor>(std::move(actor), std::move(layout));
  }
};

}  // namespace detail

/// @brief The policy file a finished `lans-train` run leaves in its run directory: the checkpoint's
/// policy with the task's action box and the run's configuration, as `lans-train export-policy` writes it.
inline constexpr const char* run_policy_file_name = "policy.lans";

/// @brief The file a policy is read from for `path`: `path` itself when it is a file, else, for a run
/// directory, its policy file (`path/policy.lans`, once the run has finished) or its checkpoint's state
/// file (`path/checkpoint/state.bin`), else the state file of the checkpoint directory
/// (`path/state.bin`) it names. Throws `std::invalid_argument` naming `path` when it does not exist or
/// is a directory that holds none of these.
[[nodiscard]] inline std::filesystem::path policy_file_of(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  if (!fs::exists(path)) throw std::invalid_argument("policy \"" + path.string() + "\" does not exist");
  if (!fs::is_directory(path)) return path;
  // A finished run's policy file holds the same actor as its checkpoint, and the box besides.
  if (fs::is_regular_file(path / run_policy_file_name)) return path / run_policy_file_name;
  if (fs::exists(checkpoint_state_path(path / "checkpoint")))
    return checkpoint_state_path(path / "checkpoint");
  if (fs::exists(checkpoint_state_path(path))) return checkpoint_state_path(path);
  throw std::invalid_argument(
      "policy \"" + path.string() +
      "\" is a directory holding no policy: neither policy.lans nor checkpoint/state.bin (a lans-train "
      "run directory) nor state.bin (a checkpoint directory)");
}

/// @brief Writes `p` to the policy file `file` atomically (the previous file, if any, stays whole until
/// the new one is durable); returns the bytes written. Throws `storage_error` naming the operation, the
/// file and the reason when the device refuses.
template <FileSystem FS = posix_file_system, SavableActor Actor>
std::uint64_t save_policy(const std::filesystem::path& file, const saved_policy<Actor>& p) {
  return write_file_atomically<FS>(file, [&](std::ostream& os) {
    record_stream out(os);
    out.file_header(policy_file_magic, policy_file_version);
    out(policy_record_tag, policy_record_version, p);
    out(make_tag("END "), 0, end_record{});
  });
}

/// @brief What a policy says of itself, read without building its networks: its input layout, its
/// action box and source (empty for a checkpoint's) and its actor's shape signature (`shape()`).
struct policy_info {
  std::filesystem::path file;             ///< the file it was read from
  bool from_checkpoint = false;           ///< a training checkpoint's state file, not a policy file
  input_layout layout;                    ///< what the actor reads
  std::vector<double> action_low;         ///< the action box (empty when unknown)
  std::vector<double> action_high;        ///< the action box (empty when unknown)
  std::string source;                     ///< the training run's configuration (empty when unknown)
  std::vector<std::int64_t> actor_shape;  ///< the actor's shape signature
};

namespace detail {

// Opens the policy at `path`, verifies its file header and the record that holds the policy (every
// checksum of it), and calls `policy_file(ar)` or `checkpoint(ar)` with an archive over that record's
// payload. Every error but a storage_error becomes a record_error naming the file.
template <FileSystem FS, class OnPolicyFile, class OnCheckpoint>
auto read_policy_record(const std::filesystem::path& path, OnPolicyFile&& policy_file,
                        OnCheckpoint&& checkpoint) {
  const std::filesystem::path file = policy_file_of(path);
  try {
    input_file<FS> f(file);
    std::istream& is = f.stream();
    file_magic magic{};
    is.read(magic.data(), magic.size());
    if (!is) throw record_error("truncated (shorter than its header)");
    is.seekg(0);
    if (magic == policy_file_magic) {
      check_file_header(is, policy_file_magic, policy_file_version, "policy file");
      const std::string payload = read_record(is, policy_record_tag, policy_record_version, "");
      end_record end;
      read_archive_record(is, make_tag("END "), 0, "", end);
      if (is.peek() != std::istream::traits_type::eof())
        throw record_error("bytes follow the END record (not a policy file as lans writes one)");
      input_archive ar(payload, "record PLCY");
      return policy_file(ar, file);
    }
    if (magic == checkpoint_state_magic) {
      check_file_header(is, checkpoint_state_magic, checkpoint_state_version, "checkpoint state");
      const record_header trnr = read_record_header(is, "");
      if (trnr.tag != make_tag("TRNR"))
        throw record_error("expected record TRNR, found " + tag_string(trnr.tag) + " (corrupt)");
      skip_record(is, trnr, "");
      const std::string payload = read_record(is, agent_record_tag, agent_record_version, "");
      input_archive ar(payload, "record AGNT");
      return checkpoint(ar, file);  // the head only: the critics that follow are the trainer's
    }
    throw record_error(
        "neither a lans policy file (magic LANSPOLI) nor a checkpoint's state file (LANSCKPT)");
  } catch (const storage_error&) {
    throw;  // names its file and operation already, and keeps its type (the device, not the data, failed)
  } catch (const record_error& e) {
    if (!e.file().empty()) throw;
    throw record_error(file, e.what());
  } catch (const std::runtime_error& e) {
    throw record_error(file, e.what());
  }
}

}  // namespace detail

/// @brief The policy at `path` (see `policy_file_of`): a policy file, or a training checkpoint's state
/// file, whose policy has no action box and no source. Throws `std::invalid_argument` for a path that
/// holds no policy, `record_error` naming the file and what is wrong for a file that is not a policy
/// (another kind, version, a truncated or corrupt record, an actor of another shape than `Actor`
/// builds), `storage_error` when the device fails.
template <SavableActor Actor = nn::actor<float>, FileSystem FS = posix_file_system>
[[nodiscard]] saved_policy<Actor> load_policy(const std::filesystem::path& path) {
  return detail::read_policy_record<FS>(
      path,
      [](input_archive& ar, const std::filesystem::path&) {
        saved_policy<Actor> p(input_layout::flat(2, 1));
        ar(p);
        ar.finish();
        return p;
      },
      [](input_archive& ar, const std::filesystem::path&) {
        detail::checkpoint_policy_reader<Actor> r;
        ar(r);
        return std::move(r.policy);
      });
}

/// @brief What the policy at `path` says of itself (`policy_info`), without building its networks: to
/// choose the actor type or the task before `load_policy`. Throws as `load_policy` does.
template <FileSystem FS = posix_file_system>
[[nodiscard]] policy_info read_policy_info(const std::filesystem::path& path) {
  return detail::read_policy_record<FS>(
      path,
      [](input_archive& ar, const std::filesystem::path& file) {
        policy_info info{file, false, {}, {}, {}, {}, {}};
        ar(field("layout", info.layout), field("action low", info.action_low),
           field("action high", info.action_high), field("source", info.source));
        ar.enter("actor");
        ar(field("shape", info.actor_shape));
        ar.leave();
        return info;
      },
      [](input_archive& ar, const std::filesystem::path& file) {
        policy_info info{file, true, {}, {}, {}, {}, {}};
        ar(field("layout", info.layout));
        ar.enter("actor");
        ar.enter("network");
        ar(field("shape", info.actor_shape));
        ar.leave();
        ar.leave();
        return info;
      });
}

}  // namespace lans
