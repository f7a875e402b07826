#pragma once
/// @file mt19937_64.hpp
/// The 64-bit Mersenne Twister of the C++ standard ([rand.predef]: std::mt19937_64, Matsumoto and
/// Nishimura 1998, 2000), written so that its state update has no data-dependent branch: the
/// same numbers as std::mt19937_64 for the same seed, drawn faster.
///
/// Why: a random scenario draws about 16 64-bit numbers per step (normal_random.hpp), and
/// libstdc++'s std::mt19937_64 (GCC 12 at -O3) refills its state with a conditional jump on the
/// low bit of every word, which is random, so half of those jumps are mispredicted (cachegrind's
/// branch simulation over 10^7 draws: 0.51 mispredictions and 40.6 instructions per draw, against
/// 0.01 and 34.0 here). Here the twist's (y & 1) ? a : 0 is the mask -(y & 1) & a. The output is
/// fixed by the standard (the 10000th draw of a default-seeded engine is 9981545732273789042), so a
/// loop may use this engine wherever it used std::mt19937_64 without changing a single random
/// stream; tests/cpp/test_mt19937_64.cpp compares the two draw by draw. No heap, no exceptions: the
/// state (312 words) is part of the object.

#include <cstdint>
#include <limits>

namespace auvtrack {

/// std::mt19937_64's engine (same parameters, seeding and output) with a branch-free state
/// update. Satisfies UniformRandomBitGenerator with full-range 64-bit output.
class Mt19937_64 {
 public:
  using result_type = std::uint64_t;
  static constexpr std::uint64_t default_seed = 5489u;

  /// The engine seeded like std::mt19937_64(seed).
  explicit Mt19937_64(std::uint64_t seed = default_seed) noexcept { this->seed(seed); }

  /// Reseeds like std::mt19937_64::seed(value) ([rand.eng.mers]: x_0 = value,
  /// x_i = f (x_{i-1} xor (x_{i-1} >> 62)) + i).
  void seed(std::uint64_t value) noexcept {
    x_[0] = value;
    for (int i = 1; i < kN; ++i)
      x_[i] = kF * (x_[i - 1] ^ (x_[i - 1] >> 62)) + static_cast<std::uint64_t>(i);
    index_ = kN;
  }

  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return std::numeric_limits<std::uint64_t>::max(); }

  /// The next number (tempered state word; the state is refilled every 312 draws).
  result_type operator()() noexcept {
    if (index_ >= kN) refill();
    std::uint64_t z = x_[index_++];
    z ^= (z >> 29) & 0x5555555555555555ull;
    z ^= (z << 17) & 0x71d67fffeda60000ull;
    z ^= (z << 37) & 0xfff7eee000000000ull;
    z ^= z >> 43;
    return z;
  }

  /// Advances the state by n draws.
  void discard(std::uint64_t n) noexcept {
    for (; n != 0; --n) (void)(*this)();
  }

  friend bool operator==(const Mt19937_64& a, const Mt19937_64& b) noexcept {
    if (a.index_ != b.index_) return false;
    for (int i = 0; i < kN; ++i)
      if (a.x_[i] != b.x_[i]) return false;
    return true;
  }
  friend bool operator!=(const Mt19937_64& a, const Mt19937_64& b) noexcept { return !(a == b); }

 private:
  static constexpr int kN = 312, kM = 156;
  static constexpr std::uint64_t kA = 0xb5026f5aa96619e9ull;
  static constexpr std::uint64_t kF = 6364136223846793005ull;
  static constexpr std::uint64_t kUpper = ~std::uint64_t{0} << 31, kLower = ~kUpper;

  /// x_i = x_{i+m} xor (y >> 1) xor (a if y is odd), y = upper bits of x_i | lower of x_{i+1},
  /// in the three ranges where i + 1 and i + m wrap around, as the standard's recurrence.
  static std::uint64_t twist(std::uint64_t xi, std::uint64_t xi1, std::uint64_t xim) noexcept {
    const std::uint64_t y = (xi & kUpper) | (xi1 & kLower);
    return xim ^ (y >> 1) ^ ((std::uint64_t{0} - (y & 1u)) & kA);
  }
  void refill() noexcept {
    int i = 0;
    for (; i < kN - kM; ++i) x_[i] = twist(x_[i], x_[i + 1], x_[i + kM]);
    for (; i < kN - 1; ++i) x_[i] = twist(x_[i], x_[i + 1], x_[i + kM - kN]);
    x_[kN - 1] = twist(x_[kN - 1], x_[0], x_[kM - 1]);
    index_ = 0;
  }

  std::uint64_t x_[kN] = {};
  int index_ = kN;
};

}  // namespace auvtrack
