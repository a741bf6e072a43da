// Deterministic mutation driver of the loader fuzz target (tests/fuzz/fuzz_loaders.hpp) for compilers
// without libFuzzer: runs every corpus file, then a fixed number of mutants of them (bit flips, byte
// overwrites with boundary values, cuts, duplications and splices) drawn from a fixed seed, so that a
// failure reproduces exactly. Under the sanitized build a crash, leak or UB report fails the test.
//
//   fuzz_driver <corpus dir> <iterations> [seed]
//   fuzz_driver --write-seeds <dir>        (writes the seed corpus)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "fuzz_loaders.hpp"
#include "lans/core/random.hpp"

namespace {

std::string mutate(const std::string& s, const std::vector<std::string>& corpus, lans::rng& g) {
  std::string m = s;
  const auto pick = [&](std::size_t n) {
    return static_cast<std::size_t>(lans::random::uniform_index(g, n));
  };
  const int edits = 1 + static_cast<int>(pick(4));
  for (int e = 0; e < edits && m.size() > 1; ++e) {
    // Position 0 is the mode byte: mutate only the payload, mostly near the start where headers are.
    const std::size_t span = pick(2) == 0 ? std::min<std::size_t>(m.size() - 1, 96) : m.size() - 1;
    const std::size_t at = 1 + pick(span);
    switch (pick(6)) {
      case 0:
        m[at] = static_cast<char>(m[at] ^ (1 << pick(8)));
        break;
      case 1: {
        static constexpr unsigned char boundary[] = {0x00, 0x01, 0x7f, 0x80, 0xfe, 0xff};
        m[at] = static_cast<char>(boundary[pick(6)]);
        break;
      }
      case 2:
        m.resize(at);
        break;
      case 3:
        m.insert(at, m.substr(at, std::min<std::size_t>(pick(64) + 1, m.size() - at)));
        break;
      case 4: {
        // An 8-byte field set to 0, 1, a huge value or -1: sizes, counts and identities.
        if (at + 8 <= m.size()) {
          static constexpr std::uint64_t values[] = {0, 1, 2, 1ULL << 31, 1ULL << 40, ~0ULL};
          const std::uint64_t v = values[pick(6)];
          std::memcpy(m.data() + at, &v, 8);
        }
        break;
      }
      default: {
        const std::string& o = corpus[pick(corpus.size())];
        if (o.size() > 1) m = m.substr(0, at) + o.substr(1 + pick(o.size() - 1));
        break;
      }
    }
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc == 3 && std::string(argv[1]) == "--write-seeds") {
    fs::create_directories(argv[2]);
    for (const auto& [name, bytes] : lans_fuzz::seeds()) lans_fuzz::put(fs::path(argv[2]) / name, bytes);
    fs::remove_all(lans_fuzz::scratch());
    return 0;
  }
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_driver <corpus dir> <iterations> [seed] | --write-seeds <dir>\n");
    return 2;
  }
  std::vector<std::string> corpus;
  std::vector<fs::path> files;
  for (const auto& f : fs::directory_iterator(argv[1])) files.push_back(f.path());
  std::sort(files.begin(), files.end());  // directory order is not portable; the mutants must be
  for (const auto& f : files) corpus.push_back(lans::read_file(f));
  if (corpus.empty()) {
    std::fprintf(stderr, "fuzz_driver: corpus %s is empty\n", argv[1]);
    return 2;
  }
  const long iterations = std::stol(argv[2]);
  lans::rng g(argc > 3 ? std::stoull(argv[3]) : 1);
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& c : corpus) lans_fuzz::run_one(reinterpret_cast<const std::uint8_t*>(c.data()), c.size());
  for (long i = 0; i < iterations; ++i) {
    const std::string m =
        mutate(corpus[static_cast<std::size_t>(lans::random::uniform_index(g, corpus.size()))], corpus, g);
    lans_fuzz::run_one(reinterpret_cast<const std::uint8_t*>(m.data()), m.size());
  }
  fs::remove_all(lans_fuzz::scratch());
  std::printf("fuzz_driver: %zu corpus inputs and %ld mutants, no crash (%.1f s)\n", corpus.size(),
              iterations, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}
