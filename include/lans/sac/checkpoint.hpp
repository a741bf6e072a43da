/// @file checkpoint.hpp
/// @brief Checkpoint files of a training run: the whole trainer, written durably and atomically, read
/// back transactionally, or the agent alone without the replay.
///
/// Layout: `char[8] "LANSCKPT"`, `u32` file version (2), then the records (see core/record_io.hpp)
/// TRNR (counters, loss sums, RNG states), AGNT (networks, optimisers, α), RPLY (replay) and an empty
/// END record that proves the file complete.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "lans/core/record_io.hpp"
#include "lans/sac/agent.hpp"

namespace lans::sac {

/// @brief Version of the checkpoint file layout.
inline constexpr std::uint32_t checkpoint_version = 2;

namespace detail {

inline constexpr std::array<char, 8> checkpoint_magic = {'L', 'A', 'N', 'S', 'C', 'K', 'P', 'T'};

inline std::ifstream open_checkpoint(const std::filesystem::path& path) {
  const std::string where = "checkpoint " + path.string();
  std::ifstream is(path, std::ios::binary);
  if (!is) throw record_error(where + ": cannot be opened");
  std::array<char, 8> magic{};
  std::uint32_t version = 0;
  is.read(magic.data(), magic.size());
  is.read(reinterpret_cast<char*>(&version), sizeof version);
  if (!is) throw record_error(where + ": truncated (shorter than its header)");
  if (magic != checkpoint_magic) throw record_error(where + ": bad magic: not a lans checkpoint");
  if (version != checkpoint_version) {
    throw record_error(where + ": file version " + std::to_string(version) + "; this build reads version " +
                       std::to_string(checkpoint_version));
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
    if (msg.rfind("checkpoint ", 0) == 0) throw;
    throw record_error("checkpoint " + path.string() + ": " + msg);
  } catch (const std::runtime_error& e) {
    throw record_error("checkpoint " + path.string() + ": " + e.what());
  }
}

}  // namespace detail

/// @brief Writes `tr`'s whole state to `path`: a crash at any moment leaves the old file or the new one.
template <class Trainer>
void save_checkpoint(const std::filesystem::path& path, const Trainer& tr) {
  write_file_atomically(path, [&](std::ostream& os) {
    os.write(detail::checkpoint_magic.data(), detail::checkpoint_magic.size());
    os.write(reinterpret_cast<const char*>(&checkpoint_version), sizeof checkpoint_version);
    tr.save(os);
    write_record(os, make_tag("END "), 0, {});
  });
}

/// @brief Restores `tr` from `path`; throws `record_error` naming the file and what is wrong (missing,
/// truncated, corrupt, another version or shape), and then leaves `tr` unchanged.
template <class Trainer>
void load_checkpoint(const std::filesystem::path& path, Trainer& tr) {
  detail::naming_file(path, [&] {
    std::ifstream is = detail::open_checkpoint(path);
    const std::string where = "checkpoint " + path.string();
    // Walk the record headers first: a file cut short or with extra bytes is refused before the
    // trainer is touched; the checksums are verified as trainer::load reads each record.
    const auto start = is.tellg();
    const std::uint64_t file_size = std::filesystem::file_size(path);
    std::uint64_t offset = static_cast<std::uint64_t>(start);
    for (const char* tag : {"TRNR", "AGNT", "RPLY", "END "}) {
      const record_header h = read_record_header(is, where);
      if (tag_string(h.tag) != tag)
        throw record_error(where + ": expected record " + tag + ", found " + tag_string(h.tag));
      offset += 16;
      if (h.size > file_size || offset + h.size + 8 > file_size) {
        throw record_error(where + ": truncated: record " + std::string(tag) + " announces " + std::to_string(h.size) +
                           " bytes, the file ends " + std::to_string(file_size - std::min(file_size, offset)) +
                           " bytes later");
      }
      offset += h.size + 8;
      skip_record(is, h, where);
    }
    if (offset != file_size)
      throw record_error(where + ": " + std::to_string(file_size - offset) + " trailing bytes after the END record");
    is.seekg(start);
    tr.load(is);
  });
}

/// @brief Loads only the agent (networks, optimisers, α) from the checkpoint at `path`, skipping the
/// replay: what evaluation and diagnostics of a trained policy need.
template <class Spec>
void load_agent(const std::filesystem::path& path, agent<Spec>& a) {
  detail::naming_file(path, [&] {
    std::ifstream is = detail::open_checkpoint(path);
    const std::string where = "checkpoint " + path.string();
    for (;;) {
      const auto pos = is.tellg();
      const record_header h = read_record_header(is, where);
      if (h.tag == make_tag("AGNT")) {
        is.seekg(pos);
        a.load(is);
        return;
      }
      if (h.tag == make_tag("END ")) throw record_error(where + ": holds no AGNT record");
      skip_record(is, h, where);
    }
  });
}

}  // namespace lans::sac
