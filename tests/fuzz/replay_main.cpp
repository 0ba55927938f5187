// A driver that runs a fuzz target's LLVMFuzzerTestOneInput on given files,
// one after another, without libFuzzer: what the normal (GCC) build compiles
// each target with, so that every target builds and replays its seeds in the
// test suite (ctest -R fuzz.replay), while scripts/fuzz.sh runs the real
// campaigns under clang. A finding aborts, as under libFuzzer; a file that
// cannot be read fails the run.
//
// Usage: pshield_fuzz_replay_TARGET FILE...

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  constexpr std::size_t kLimit = std::size_t{1} << 20;  // seeds are small; refuse anything else
  int replayed = 0;
  for (int i = 1; i < argc; ++i) {
    std::ifstream in(argv[i], std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "fuzz replay: cannot read %s\n", argv[i]);
      return 2;
    }
    std::vector<char> bytes;
    char buf[4096];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
      bytes.insert(bytes.end(), buf, buf + in.gcount());
      if (bytes.size() > kLimit) {
        std::fprintf(stderr, "fuzz replay: %s is larger than 1 MiB\n", argv[i]);
        return 2;
      }
    }
    (void)LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    ++replayed;
  }
  if (replayed == 0) {
    std::fputs("fuzz replay: no input files\n", stderr);
    return 2;
  }
  std::printf("fuzz replay: %d inputs, no finding\n", replayed);
  return 0;
}
