#pragma once
// The runtime's random numbers: xoshiro256** (Blackman and Vigna 2018),
// seeded through splitmix64, with the two draws the learners need defined
// here rather than by a standard library's distributions, so that the same
// seed gives the same trace with any compiler. Small (32 bytes), so every
// agent keeps its own stream.

#include <cstddef>
#include <cstdint>
#include <limits>

namespace pshield {

// splitmix64 of (seed, k): the seed of the k-th independent stream derived
// from one seed (per agent, per epoch).
[[nodiscard]] constexpr std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t k) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (k + 1);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

class Rng {
 public:
  using result_type = std::uint64_t;
  explicit Rng(std::uint64_t seed = 1) noexcept { this->seed(seed); }
  void seed(std::uint64_t seed) noexcept {
    for (auto& w : s_) {
      seed += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
      w = z ^ (z >> 31U);
    }
  }
  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return std::numeric_limits<result_type>::max(); }
  result_type operator()() noexcept {
    const std::uint64_t out = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17U;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return out;
  }
  // Uniform in [0, 1), 53 bits.
  double unit() noexcept { return static_cast<double>((*this)() >> 11U) * 0x1.0p-53; }
  // Uniform in [0, n) for 1 <= n < 2^32 (multiply-shift on the high 32
  // bits; the bias is below n / 2^32, negligible for the action counts here).
  std::size_t below(std::size_t n) noexcept {
    return static_cast<std::size_t>((((*this)() >> 32U) * static_cast<std::uint64_t>(n)) >> 32U);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
};

}  // namespace pshield
