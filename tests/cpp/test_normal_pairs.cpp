// The normal variates of the random scenarios (disturbances.hpp) since both variates of each
// Box-Muller pair are used: deterministic, standard, uncorrelated within a pair and across
// pairs, and the Gauss-Markov step with its coefficients kept gives the stationary variance.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "auvtrack/disturbances.hpp"

namespace auvtrack {
namespace {

TEST(NormalPairs, FirstOfPairIsTheSingleVariate) {
  std::mt19937_64 a(7), b(7);
  for (int i = 0; i < 1000; ++i) {
    double n0, n1;
    detail::standard_normal_pair(a, n0, n1);
    EXPECT_EQ(n0, detail::standard_normal(b));
  }
}

TEST(NormalPairs, VectorsAreDeterministicStandardAndUncorrelated) {
  std::mt19937_64 a(42), b(42);
  const int n = 100000;
  double sum[12] = {}, sum2[12] = {}, within = 0, across = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix<double, 12, 1> x = detail::standard_normal_vector<double, 12>(a);
    ASSERT_EQ(x, (detail::standard_normal_vector<double, 12>(b)));
    for (int i = 0; i < 12; ++i) {
      sum[i] += x[i];
      sum2[i] += x[i] * x[i];
    }
    within += x[0] * x[1];  // the two variates of one pair
    across += x[1] * x[2];  // neighbours from two pairs
  }
  // Standard errors: 1/sqrt(n) = 0.0032 for means and correlations, sqrt(2/n) for variances.
  for (int i = 0; i < 12; ++i) {
    EXPECT_NEAR(sum[i] / n, 0.0, 0.015) << i;
    EXPECT_NEAR(sum2[i] / n, 1.0, 0.025) << i;
  }
  EXPECT_NEAR(within / n, 0.0, 0.015);
  EXPECT_NEAR(across / n, 0.0, 0.015);
}

TEST(NormalPairs, OddDimensionsUseWholePairs) {
  // A 3-vector takes two pairs (four uniform draws): the next draw starts a fresh pair.
  std::mt19937_64 a(3), b(3);
  (void)detail::standard_normal_vector<double, 3>(a);
  for (int i = 0; i < 4; ++i) (void)b();
  EXPECT_EQ(a(), b());
}

TEST(NormalPairs, GaussMarkovKeepsItsCoefficientsPerStep) {
  // The kept a = exp(-h/T) must follow a change of h: the stationary variance sigma^2 holds for
  // alternating steps, and the deterministic relaxation matches exp(-t/T) exactly.
  const double T = 2.0;
  GaussMarkov<double, 1> still(Eigen::Matrix<double, 1, 1>(0.0), Eigen::Matrix<double, 1, 1>(0.0),
                               T);
  still.reset(Eigen::Matrix<double, 1, 1>(1.0));
  std::mt19937_64 gen(1);
  double expected = 1.0;  // the recurrence with a formed afresh at every step
  for (int k = 0; k < 50; ++k) {
    const double h = (k % 2 == 0) ? 0.1 : 0.25;
    still.step(h, gen);
    expected = 0.0 + std::exp(-h / T) * (expected - 0.0);
    ASSERT_EQ(still.value()[0], expected) << k;
  }
  EXPECT_NEAR(still.value()[0], std::exp(-25 * (0.1 + 0.25) / T), 1e-12);
  const double sigma = 0.3;
  GaussMarkov<double, 1> gm(Eigen::Matrix<double, 1, 1>(0.0), Eigen::Matrix<double, 1, 1>(sigma),
                            T);
  double s2 = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    gm.step((k % 2 == 0) ? 0.5 : 1.5, gen);
    s2 += gm.value()[0] * gm.value()[0];
  }
  EXPECT_NEAR(s2 / n, sigma * sigma, 0.1 * sigma * sigma);
}

}  // namespace
}  // namespace auvtrack
