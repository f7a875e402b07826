#pragma once
// Shared helpers of the C++ tests: a seeded generator of random rotations and vectors.
// It includes only what it needs, so that a test rebuilds only when a header it uses changes.
#include <random>

#include "auvtrack/so3.hpp"
#include "auvtrack/types.hpp"

namespace auvtrack::test {

template <typename S>
struct Random {
  explicit Random(unsigned seed = 12345u) : gen(seed) {}
  std::mt19937 gen;
  S uniform(S a, S b) { return std::uniform_real_distribution<double>(double(a), double(b))(gen); }
  Vector3<S> vector3(S scale = S(1)) {
    return Vector3<S>(uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale));
  }
  Vector6<S> vector6(S scale = S(1)) {
    Vector6<S> v;
    for (int i = 0; i < 6; ++i) v[i] = uniform(-scale, scale);
    return v;
  }
  /// A rotation with a uniformly random axis and an angle uniform in [0, max_angle].
  Matrix3<S> rotation(S max_angle = kPi<S>) {
    Vector3<S> axis = vector3();
    axis.normalize();
    return so3::exp<S>(Vector3<S>(uniform(S(0), max_angle) * axis));
  }
};

}  // namespace auvtrack::test
