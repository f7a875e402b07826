// Mt19937_64 (mt19937_64.hpp) is std::mt19937_64 draw for draw: the standard's check value, many
// seeds across many refills of the state, reseeding and discard, and use as the generator of
// the normal variates.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "auvtrack/mt19937_64.hpp"
#include "auvtrack/normal_random.hpp"

namespace auvtrack {
namespace {

TEST(Mt19937_64, TheStandardsCheckValue) {
  Mt19937_64 gen;  // [rand.predef]: the 10000th draw of a default-constructed mt19937_64
  gen.discard(9999);
  EXPECT_EQ(gen(), 9981545732273789042ull);
}

TEST(Mt19937_64, EqualsStdMt19937_64) {
  for (std::uint64_t seed :
       {0ull, 1ull, 7ull, 42ull, 5489ull, 0xffffffffffffffffull, 0x123456789abcdef0ull}) {
    Mt19937_64 ours(seed);
    std::mt19937_64 theirs(seed);
    for (int i = 0; i < 100000; ++i) ASSERT_EQ(ours(), theirs()) << seed << " " << i;
  }
}

TEST(Mt19937_64, ReseedAndCompare) {
  Mt19937_64 a(3), b(4);
  EXPECT_NE(a, b);
  (void)a();
  b.seed(3);
  EXPECT_NE(a, b);  // a has drawn once
  (void)b();
  EXPECT_EQ(a, b);
  std::mt19937_64 c(3);
  c.discard(1);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a(), c());
}

TEST(Mt19937_64, SameNormalStreamAsStd) {
  Mt19937_64 ours(11);
  std::mt19937_64 theirs(11);
  for (int i = 0; i < 100000; ++i) {
    ASSERT_EQ(standard_normal<double>(ours), standard_normal<double>(theirs)) << i;
    ASSERT_EQ(standard_normal<float>(ours), standard_normal<float>(theirs)) << i;
  }
}

}  // namespace
}  // namespace auvtrack
