// Runs a libFuzzer-style target (LLVMFuzzerTestOneInput) without libFuzzer, so the fuzz
// targets of hal/linux's decoders build and run with GCC as ordinary tests: the files named
// on the command line first (a corpus or a crash reproducer), then `--random N` inputs from
// a fixed-seed generator (same inputs every run), 0 to 64 bytes long. With clang, link the
// same target file with -fsanitize=fuzzer instead of this driver for real fuzzing.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  unsigned long random_inputs = 100000;
  std::size_t files = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--random") == 0 && i + 1 < argc) {
      random_inputs = std::strtoul(argv[++i], nullptr, 10);
      continue;
    }
    std::ifstream in(argv[i], std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "fuzz driver: cannot read %s\n", argv[i]);
      return 2;
    }
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
    (void)LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
    ++files;
  }
  std::uint32_t x = 0x9E3779B9u;  // xorshift32
  std::vector<std::uint8_t> buf(64);
  for (unsigned long n = 0; n < random_inputs; ++n) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    const std::size_t size = x % (buf.size() + 1);
    for (std::size_t i = 0; i < size; ++i) {
      x ^= x << 13;
      x ^= x >> 17;
      x ^= x << 5;
      buf[i] = static_cast<std::uint8_t>(x);
    }
    (void)LLVMFuzzerTestOneInput(buf.data(), size);
  }
  std::printf("fuzz driver: %zu files and %lu random inputs, no crash\n", files, random_inputs);
  return 0;
}
