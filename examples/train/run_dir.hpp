// Run directories of lans-train: resolved config, metrics CSV, atomic checksummed checkpoints.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace lans_train {

namespace fs = std::filesystem;

inline std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001B3ULL;
  }
  return h;
}

// Write to a temporary sibling, flush, then rename: a reader (or a resumed run) sees the old file or
// the new one, never half of one, whenever the process is killed.
inline void write_atomically(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) throw std::runtime_error("cannot write " + tmp.string());
    os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    os.flush();
    if (!os) throw std::runtime_error("short write to " + tmp.string());
  }
  fs::rename(tmp, path);
}

inline std::string read_file(const fs::path& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

constexpr char checkpoint_magic[8] = {'L', 'A', 'N', 'S', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t checkpoint_version = 1;

// magic | version | payload size | payload | FNV-1a of payload.
inline std::string frame_checkpoint(const std::string& payload) {
  std::string out(checkpoint_magic, 8);
  const std::uint32_t v = checkpoint_version;
  const std::uint64_t n = payload.size(), sum = fnv1a64(payload);
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  out += payload;
  out.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  return out;
}

// The payload, or an exception that says what is wrong with the file.
inline std::string unframe_checkpoint(const fs::path& path) {
  const std::string bytes = read_file(path);
  const std::string where = "checkpoint " + path.string() + ": ";
  if (bytes.size() < 8 + 4 + 8 + 8)
    throw std::runtime_error(where + "truncated (" + std::to_string(bytes.size()) + " bytes)");
  if (bytes.compare(0, 8, std::string(checkpoint_magic, 8)) != 0)
    throw std::runtime_error(where + "bad magic: not a lans checkpoint");
  std::uint32_t v = 0;
  std::uint64_t n = 0, sum = 0;
  std::memcpy(&v, bytes.data() + 8, sizeof v);
  std::memcpy(&n, bytes.data() + 12, sizeof n);
  if (v != checkpoint_version)
    throw std::runtime_error(where + "version " + std::to_string(v) + ", this program reads version " +
                             std::to_string(checkpoint_version));
  if (bytes.size() != 20 + n + 8)
    throw std::runtime_error(where + "truncated: header announces " + std::to_string(n) +
                             " payload bytes, file has " +
                             std::to_string(bytes.size() >= 28 ? bytes.size() - 28 : 0));
  std::string payload = bytes.substr(20, n);
  std::memcpy(&sum, bytes.data() + 20 + n, sizeof sum);
  if (fnv1a64(payload) != sum) throw std::runtime_error(where + "checksum mismatch: the file is corrupt");
  return payload;
}

// Keeps the first `rows` data rows of a CSV with a header (rows written after the checkpoint are
// produced again by the resumed run).
inline void truncate_csv(const fs::path& path, std::int64_t rows) {
  if (!fs::exists(path)) return;
  std::istringstream in(read_file(path));
  std::string line, out;
  std::int64_t k = -1;
  while (std::getline(in, line) && k < rows) {
    out += line + "\n";
    ++k;
  }
  write_atomically(path, out);
}

}  // namespace lans_train
