#pragma once
// Shared helpers of the microbenchmarks: repetitions with min/median/max statistics, the ODIN
// surrogate's parameters, and a seeded generator of realistic inputs (no clock seeding).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "auvtrack/auvtrack.hpp"

namespace auvtrack::bench {

/// Repetitions of every benchmark; each repetition is one measured run of many iterations.
inline constexpr int kRepetitions = 10;

inline double min_of(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}
inline double max_of(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

/// kRepetitions repetitions, reporting only the aggregates: mean, median, stddev, cv (Google
/// Benchmark's own) plus min and max (the worst case matters in a control loop).
inline void statistics(benchmark::internal::Benchmark* b) {
  b->Repetitions(kRepetitions)
      ->ReportAggregatesOnly(true)
      ->ComputeStatistics("min", &min_of)
      ->ComputeStatistics("max", &max_of);
}

/// The ODIN surrogate (python/auvtrack/data/vehicles/odin.toml), the paper reproduction's plant.
template <typename S>
VehicleParameters<S> odin_parameters() {
  return odin_surrogate<S>();  // presets.hpp, checked against the TOML file by test_presets
}

/// Seeded inputs of the size met in the paper's runs (angles up to pi, speeds ~1).
template <typename S>
struct Inputs {
  explicit Inputs(unsigned seed = 20261214u) : gen(seed) {}
  std::mt19937 gen;
  S uniform(S a, S b) {
    return S(std::uniform_real_distribution<double>(double(a), double(b))(gen));
  }
  Vector3<S> vector3(S scale = S(1)) {
    return Vector3<S>(uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale));
  }
  Vector6<S> vector6(S scale = S(1)) {
    Vector6<S> v;
    for (int i = 0; i < 6; ++i) v[i] = uniform(-scale, scale);
    return v;
  }
  Matrix3<S> rotation(S max_angle = S(3)) {
    Vector3<S> axis = vector3();
    axis.normalize();
    return so3::exp<S>(Vector3<S>(uniform(S(0), max_angle) * axis));
  }
  State<S> state() {
    State<S> x;
    x.R = rotation();
    x.p = vector3(S(5));
    x.V = vector6();
    return x;
  }
};

}  // namespace auvtrack::bench
