// The normal vectors of the random scenarios (disturbances.hpp), drawn from normal_random.hpp's
// ziggurat since issue 16 (they were Box-Muller pairs before; the stream of a seed changed by
// design): entry i is the i-th variate of the generator, vectors are deterministic, standard
// and uncorrelated between entries, the float vectors come from the float generator, the small
// rotations of the attitude noise equal so3::exp, and the Gauss-Markov step with its
// coefficients kept gives the stationary variance.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "auvtrack/disturbances.hpp"

namespace auvtrack {
namespace {

TEST(NormalVectors, EntriesAreConsecutiveVariates) {
  // The vector's entries are the generator's variates in index order, for odd and even sizes,
  // and the next draw continues the stream (no variate is discarded).
  std::mt19937_64 a(7), b(7);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Matrix<double, 3, 1> x = detail::standard_normal_vector<double, 3>(a);
    const Eigen::Matrix<double, 12, 1> y = detail::standard_normal_vector<double, 12>(a);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(x[i], standard_normal<double>(b)) << k;
    for (int i = 0; i < 12; ++i) ASSERT_EQ(y[i], standard_normal<double>(b)) << k;
  }
  EXPECT_EQ(a(), b());
}

TEST(NormalVectors, FloatVectorsUseTheFloatGenerator) {
  std::mt19937_64 a(8), b(8);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Matrix<float, 6, 1> x = detail::standard_normal_vector<float, 6>(a);
    for (int i = 0; i < 6; ++i) ASSERT_EQ(x[i], standard_normal<float>(b)) << k;
  }
}

TEST(NormalVectors, VectorsAreDeterministicStandardAndUncorrelated) {
  std::mt19937_64 a(42), b(42);
  const int n = 100000;
  double sum[12] = {}, sum2[12] = {}, first = 0, neighbours = 0, far = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix<double, 12, 1> x = detail::standard_normal_vector<double, 12>(a);
    ASSERT_EQ(x, (detail::standard_normal_vector<double, 12>(b)));
    for (int i = 0; i < 12; ++i) {
      sum[i] += x[i];
      sum2[i] += x[i] * x[i];
    }
    first += x[0] * x[1];
    neighbours += x[1] * x[2];
    far += x[0] * x[11];
  }
  // Standard errors: 1/sqrt(n) = 0.0032 for means and correlations, sqrt(2/n) for variances.
  for (int i = 0; i < 12; ++i) {
    EXPECT_NEAR(sum[i] / n, 0.0, 0.015) << i;
    EXPECT_NEAR(sum2[i] / n, 1.0, 0.025) << i;
  }
  EXPECT_NEAR(first / n, 0.0, 0.015);
  EXPECT_NEAR(neighbours / n, 0.0, 0.015);
  EXPECT_NEAR(far / n, 0.0, 0.015);
}

TEST(NormalVectors, NoiseRotationIsTheExponential) {
  // The attitude noise's rotation (Taylor coefficients below 0.1 rad) against so3::exp, on both
  // sides of the switch and at zero.
  std::mt19937_64 gen(4);
  EXPECT_EQ(detail::noise_rotation<double>(Vector3<double>::Zero()), Matrix3<double>::Identity());
  for (double scale : {1e-9, 1e-4, 0.002, 0.01, 0.05, 0.0577, 0.0578, 0.2, 1.0}) {
    for (int k = 0; k < 200; ++k) {
      const Vector3<double> w = scale * detail::standard_normal_vector<double, 3>(gen);
      const Matrix3<double> R = detail::noise_rotation<double>(w);
      EXPECT_LE((R - so3::exp<double>(w)).cwiseAbs().maxCoeff(), 4e-16) << scale;
      // orthogonal to rounding (so3::exp itself reaches 1.3e-15 at 1 rad)
      EXPECT_LE((R.transpose() * R - Matrix3<double>::Identity()).cwiseAbs().maxCoeff(), 3e-15);
    }
  }
  const Vector3<float> wf(0.01f, -0.02f, 0.005f);
  EXPECT_LE((detail::noise_rotation<float>(wf) - so3::exp<float>(wf)).cwiseAbs().maxCoeff(), 2e-7f);
}

TEST(NormalVectors, GaussMarkovKeepsItsCoefficientsPerStep) {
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
