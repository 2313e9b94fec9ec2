// Without libFuzzer (GCC builds): runs the fuzz target over pseudo-random inputs and over
// mutations of valid frames, so the invariants are exercised in every build. The real
// coverage-guided run is the clang build (README.md in this folder).
#include <array>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "proto/frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main() {
  std::uint32_t x = 0x12345678;
  auto next = [&x] {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return x;
  };
  std::array<std::uint8_t, ge::proto::kMaxWireFrameSize> wire{};
  ge::proto::MotorState ms;
  ms.left_encoder_counts = 42;
  const std::size_t n = ge::proto::encode_message(ms, 3, wire);
  for (int iter = 0; iter < 20000; ++iter) {
    std::vector<std::uint8_t> in(1 + next() % 300);
    for (auto& b : in) b = static_cast<std::uint8_t>(next());
    if (iter % 2 == 0) {  // a valid frame with a few flipped bytes, inside garbage
      const std::size_t at = 1 + next() % in.size();
      in.insert(in.begin() + static_cast<std::ptrdiff_t>(at > in.size() ? in.size() : at),
                wire.begin(), wire.begin() + static_cast<std::ptrdiff_t>(n));
      for (int k = 0; k < static_cast<int>(next() % 3); ++k) in[next() % in.size()] ^= 0x5A;
    }
    LLVMFuzzerTestOneInput(in.data(), in.size());
  }
  std::printf("20000 inputs, invariants held\n");
  return 0;
}
