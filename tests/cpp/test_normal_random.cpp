// The ziggurat normal generator of normal_random.hpp: its tables against a recomputation with
// the C++ library, the distribution of its variates (moments, Kolmogorov-Smirnov and chi-square
// against the normal CDF, the tails), determinism for a seed and across generators, the draws it
// takes, and no heap. Every statistical tolerance is about 4 to 5 standard errors of the fixed
// sample, so a biased or broken generator fails while this seed passes with margin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "allocation_counter.hpp"
#include "auvtrack/normal_random.hpp"

namespace auvtrack {
namespace {

using detail::kZigguratF;
using detail::kZigguratLayers;
using detail::kZigguratR;
using detail::kZigguratV;
using detail::kZigguratX;

long double f(long double x) {
  return std::exp(-0.5L * x * x);
}

TEST(NormalRandom, TablesMatchARecomputation) {
  const long double r = kZigguratR, v = kZigguratV;
  const long double pi = 3.14159265358979323846264338327950288L;
  // v = r f(r) + int_r^inf f = r f(r) + sqrt(pi / 2) erfc(r / sqrt 2)
  const long double v_check = r * f(r) + std::sqrt(pi / 2) * std::erfc(r / std::sqrt(2.0L));
  EXPECT_NEAR(static_cast<double>(v_check / v), 1.0, 1e-14);
  EXPECT_NEAR(kZigguratX[0] / static_cast<double>(v / f(r)), 1.0, 1e-15);
  EXPECT_EQ(kZigguratX[1], kZigguratR);
  EXPECT_EQ(kZigguratX[kZigguratLayers], 0.0);
  EXPECT_EQ(kZigguratF[0], 0.0);
  EXPECT_EQ(kZigguratF[kZigguratLayers], 1.0);
  for (int i = 1; i < kZigguratLayers; ++i) {
    const long double x = kZigguratX[i];
    ASSERT_LT(kZigguratX[i + 1], kZigguratX[i]) << i;  // layers narrow towards the top
    // F = f(X): the table's F is f at the exact X, so it differs from f(X rounded) by the
    // rounding of X, X^2 times its relative error (2^-53), plus F's own rounding.
    const double tol = 1.2e-16 * static_cast<double>(1 + x * x);
    EXPECT_NEAR(static_cast<double>(f(x) / kZigguratF[i]), 1.0, tol) << i;
    // X[i + 1] = f^-1(f(X[i]) + v / X[i]) from the table's own X[i]: every layer has area v.
    const long double y = f(x) + v / x;
    if (i + 1 < kZigguratLayers) {
      const long double next = std::sqrt(-2.0L * std::log(y));
      EXPECT_NEAR(static_cast<double>(next / kZigguratX[i + 1]), 1.0, 1e-13) << i;
    } else {
      EXPECT_NEAR(static_cast<double>(y), 1.0, 1e-13);  // the top layer ends at f = 1: X = 0
    }
    EXPECT_NEAR(static_cast<double>(x * (kZigguratF[i + 1] - f(x)) / v), 1.0, 1e-12) << i;
  }
  EXPECT_NEAR(kZigguratX[0] * kZigguratF[1] / kZigguratV, 1.0, 1e-15);  // the base layer's area
}

TEST(NormalRandom, FloatTablesAreTheDoubleTablesRounded) {
  for (int i = 0; i <= kZigguratLayers; ++i) {
    EXPECT_EQ(detail::kZiggurat<float>.x[i], static_cast<float>(kZigguratX[i]));
    EXPECT_EQ(detail::kZiggurat<float>.f[i], static_cast<float>(kZigguratF[i]));
    EXPECT_EQ(detail::kZiggurat<double>.x[i], kZigguratX[i]);
  }
}

TEST(NormalRandom, FastPathFraction) {
  // The fraction of draws accepted at once, sum_i X[i + 1] / X[i] / 256: what makes the
  // generator cheap (and what the header comment states).
  double fast = 0;
  for (int i = 0; i < kZigguratLayers; ++i) fast += kZigguratX[i + 1] / kZigguratX[i];
  fast /= kZigguratLayers;
  EXPECT_NEAR(fast, 0.985, 0.0005);
}

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

template <typename T>
std::vector<double> draws(std::uint64_t seed, int n) {
  std::mt19937_64 gen(seed);
  std::vector<double> x(static_cast<std::size_t>(n));
  for (double& v : x) v = static_cast<double>(standard_normal<T>(gen));
  return x;
}

template <typename T>
void check_distribution(std::uint64_t seed, int n) {
  std::vector<double> x = draws<T>(seed, n);
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0;
  for (double v : x) {
    ASSERT_TRUE(std::isfinite(v));
    m1 += v;
  }
  m1 /= n;
  for (double v : x) {
    const double d = v - m1;
    m2 += d * d;
    m3 += d * d * d;
    m4 += d * d * d * d;
  }
  m2 /= n;
  m3 /= n;
  m4 /= n;
  // Standard errors: 1/sqrt(n) for the mean, sqrt(2/n) for the variance, sqrt(6/n) for the
  // skewness, sqrt(24/n) for the excess kurtosis.
  const double se = 1.0 / std::sqrt(static_cast<double>(n));
  EXPECT_NEAR(m1, 0.0, 5 * se);
  EXPECT_NEAR(m2, 1.0, 5 * std::sqrt(2.0) * se);
  EXPECT_NEAR(m3 / std::pow(m2, 1.5), 0.0, 5 * std::sqrt(6.0) * se);
  EXPECT_NEAR(m4 / (m2 * m2) - 3.0, 0.0, 5 * std::sqrt(24.0) * se);

  // Chi-square over bins of width 0.25 on [-4, 4] and the two tails beyond (34 bins, 33 degrees
  // of freedom: 63.9 is the 0.1 % critical value).
  const int bins = 34;
  std::vector<double> count(bins, 0.0);
  for (double v : x) {
    const int b = v < -4.0   ? 0
                  : v >= 4.0 ? bins - 1
                             : std::min(1 + static_cast<int>((v + 4.0) / 0.25), bins - 2);
    count[static_cast<std::size_t>(b)] += 1;
  }
  double chi2 = 0;
  for (int b = 0; b < bins; ++b) {
    const double lo = b == 0 ? -INFINITY : -4.0 + 0.25 * (b - 1);
    const double hi = b == bins - 1 ? INFINITY : -4.0 + 0.25 * b;
    const double expected = n * (normal_cdf(hi) - normal_cdf(lo));
    chi2 += (count[b] - expected) * (count[b] - expected) / expected;
  }
  EXPECT_LT(chi2, 63.9);

  // Kolmogorov-Smirnov: sqrt(n) D below 1.95 (the 0.1 % critical value).
  std::sort(x.begin(), x.end());
  double d = 0;
  for (int i = 0; i < n; ++i) {
    const double c = normal_cdf(x[i]);
    d = std::max({d, c - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - c});
  }
  EXPECT_LT(std::sqrt(static_cast<double>(n)) * d, 1.95);
}

TEST(NormalRandom, DoubleDistribution) {
  check_distribution<double>(2026, 1000000);
}
TEST(NormalRandom, FloatDistribution) {
  check_distribution<float>(2027, 1000000);
}

template <typename T>
void check_tails(std::uint64_t seed) {
  // 10^7 draws: the fractions beyond 3 and 4 sigma and beyond the ziggurat's r (the tail
  // algorithm's region), each within 4 binomial standard errors; no variate is beyond 7.
  const int n = 10000000;
  std::mt19937_64 gen(seed);
  double beyond3 = 0, beyond4 = 0, beyond_r = 0, largest = 0;
  const double r = kZigguratR;
  for (int i = 0; i < n; ++i) {
    const double v = std::abs(static_cast<double>(standard_normal<T>(gen)));
    beyond3 += v > 3.0;
    beyond4 += v > 4.0;
    beyond_r += v > r;
    largest = std::max(largest, v);
  }
  for (auto [count, x] : {std::pair{beyond3, 3.0}, {beyond4, 4.0}, {beyond_r, r}}) {
    const double p = std::erfc(x / std::sqrt(2.0));  // P(|X| > x)
    EXPECT_NEAR(count, n * p, 4 * std::sqrt(n * p * (1 - p))) << x;
  }
  EXPECT_GT(largest, 4.5);  // the tail is reached (P(max of 10^7 <= 4.5) is about 1e-30)
  EXPECT_LT(largest, 7.0);
}

TEST(NormalRandom, DoubleTails) {
  check_tails<double>(31);
}
TEST(NormalRandom, FloatTails) {
  check_tails<float>(32);
}

TEST(NormalRandom, SignsAndLayersAreBalanced) {
  // Half the variates are negative, and the distribution is symmetric layer by layer: the
  // fraction in |x| < 0.5 on either side.
  std::mt19937_64 gen(5);
  const int n = 1000000;
  double negative = 0, small_neg = 0, small_pos = 0;
  for (int i = 0; i < n; ++i) {
    const double v = standard_normal<double>(gen);
    negative += v < 0;
    small_neg += v < 0 && v > -0.5;
    small_pos += v >= 0 && v < 0.5;
  }
  EXPECT_NEAR(negative / n, 0.5, 4 * 0.5 / std::sqrt(n));
  const double p = 0.5 * std::erf(0.5 / std::sqrt(2.0));
  EXPECT_NEAR(small_neg / n, p, 4 * std::sqrt(p * (1 - p) / n));
  EXPECT_NEAR(small_pos / n, p, 4 * std::sqrt(p * (1 - p) / n));
}

TEST(NormalRandom, DeterministicForASeed) {
  std::mt19937_64 a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100000; ++i) {
    const double x = standard_normal<double>(a);
    ASSERT_EQ(x, standard_normal<double>(b)) << i;
    differs = differs || x != standard_normal<double>(c);
  }
  EXPECT_TRUE(differs);
}

TEST(NormalRandom, PinnedStream) {
  // The first variates of std::mt19937_64(42) (whose output the standard fixes): the stream the
  // scenarios use. These are fast-path values, u X[i], exact in IEEE arithmetic, so they are the
  // same on every platform; a change here changes every random scenario.
  std::mt19937_64 gen(42);
  const double expected[] = {0x1.63484f0f978c4p-1,  0x1.9e550f30fc66ap-1,  -0x1.16a15bb1ac6b4p+1,
                             -0x1.09870054b4c3ep-2, -0x1.aae069a82ce88p+0, -0x1.2d077f20b8425p-3,
                             0x1.6063cd3b652a2p+0,  -0x1.75516a2527a7fp+0};
  for (double e : expected) EXPECT_EQ(standard_normal<double>(gen), e);
}

/// SplitMix64 (Steele, Lea and Flood 2014): another full-range 64-bit generator.
struct SplitMix64 {
  using result_type = std::uint64_t;
  std::uint64_t state;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<std::uint64_t>::max(); }
  result_type operator()() noexcept {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
};

/// A generator that counts its draws.
struct Counting {
  using result_type = std::uint64_t;
  std::mt19937_64 gen;
  long calls = 0;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<std::uint64_t>::max(); }
  result_type operator()() noexcept {
    ++calls;
    return gen();
  }
};

TEST(NormalRandom, AnyFullRange64BitGenerator) {
  SplitMix64 gen{12345};
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double v = standard_normal<double>(gen);
    sum += v;
    sum2 += v * v;
  }
  EXPECT_NEAR(sum / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 5 * std::sqrt(2.0 / n));
}

TEST(NormalRandom, OneDrawAlmostAlways) {
  // The fast path takes one draw; the wedge two (and a fresh start when rejected), the tail three
  // or more: about 1.5 % of the variates are slower, so n variates take between n and 1.03 n.
  Counting gen{std::mt19937_64(9)};
  const int n = 1000000;
  for (int i = 0; i < n; ++i) (void)standard_normal<double>(gen);
  EXPECT_GT(gen.calls, n + n / 200);
  EXPECT_LT(gen.calls, n + n * 3 / 100);
}

TEST(NormalRandom, NoHeap) {
  std::mt19937_64 gen(1);
  double sum = 0;
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 100000; ++i)
    sum += standard_normal<double>(gen) + standard_normal<float>(gen);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
  // The counter itself must see allocations, or the zero above would prove nothing.
  g_counting = true;
  auto* p = new std::vector<double>(100);
  g_counting = false;
  delete p;
  EXPECT_GE(g_allocations.load(), 1);
}

}  // namespace
}  // namespace auvtrack
