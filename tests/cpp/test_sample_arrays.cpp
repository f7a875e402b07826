// SampleArrays (sample_arrays.hpp): simulate()'s samples written into arrays, any of them left
// out, and the rotation error computed only for a recorder that reads it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/sample_arrays.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/so3.hpp"

namespace auvtrack {
namespace {

/// One array per quantity (vectors of the right size); `keep` chooses which the writer gets.
template <typename S>
struct Arrays {
  explicit Arrays(std::int64_t n) {
    for (int k = 0; k < kSampleFieldCount; ++k)
      data[k].assign(static_cast<std::size_t>(kSampleFields<S>[k].width * n), S(-7));
  }
  SampleArrays<S> writer(unsigned keep = (1u << kSampleFieldCount) - 1u) {
    SampleArrays<S> w;
    for (int k = 0; k < kSampleFieldCount; ++k)
      if ((keep >> k) & 1u) w.*(kSampleFields<S>[k].array) = data[k].data();
    return w;
  }
  std::vector<S> data[kSampleFieldCount];
};

template <typename S>
SimulationOptions<S> options(S duration) {
  SimulationOptions<S> o;
  o.duration = duration;
  o.dt = S(1e-3);
  o.record_every = 3;
  return o;
}

State<double> start() {
  State<double> x;
  x.p << 5, 0, 0;
  return x;
}

/// Controller 2+ on the ODIN surrogate from eq. (47), recorded by `record`.
template <class Traj, class Recorder>
SimulationOutcome<double> run(const Traj& trajectory, const SimulationOptions<double>& o,
                              Recorder&& record) {
  const Vehicle<double> vehicle(odin_surrogate<double>());
  HierarchicalRise<double> controller;
  return simulate(vehicle, controller, trajectory, start(), o, record);
}

TEST(SampleArrays, FieldsAreTheNineQuantitiesOfAResultInOrder) {
  const char* names[] = {"t", "p", "R", "V", "u", "p_d", "R_d", "position_error", "rotation_error"};
  const int widths[] = {1, 3, 9, 6, 6, 3, 9, 1, 1};
  int total = 0;
  for (int k = 0; k < kSampleFieldCount; ++k) {
    EXPECT_STREQ(kSampleFields<double>[k].name, names[k]);
    EXPECT_EQ(kSampleFields<double>[k].width, widths[k]);
    total += widths[k];
  }
  EXPECT_EQ(total, kSampleWidth);
}

TEST(SampleArrays, WritesWhatALambdaRecorderSees) {
  const Helix<double> helix;
  const SimulationOptions<double> o = options(2.0);
  Arrays<double> arrays(o.samples());
  ASSERT_EQ(run(helix, o, arrays.writer()).samples, o.samples());

  std::vector<double> expected;
  run(helix, o, [&](std::int64_t i, const Sample<double>& s) {
    const std::int64_t n = o.samples();
    expected.resize(static_cast<std::size_t>(kSampleWidth * n));
    double* t = expected.data();
    double* p = t + n;
    double* R = p + 3 * n;
    double* V = R + 9 * n;
    double* u = V + 6 * n;
    double* p_d = u + 6 * n;
    double* R_d = p_d + 3 * n;
    double* pe = R_d + 9 * n;
    double* re = pe + n;
    t[i] = s.t;
    for (int r = 0; r < 3; ++r) {
      p[3 * i + r] = s.state.p[r];
      p_d[3 * i + r] = s.reference.p[r];
      for (int col = 0; col < 3; ++col) {
        R[9 * i + 3 * r + col] = s.state.R(r, col);  // row-major
        R_d[9 * i + 3 * r + col] = s.reference.R(r, col);
      }
    }
    for (int j = 0; j < 6; ++j) {
      V[6 * i + j] = s.state.V[j];
      u[6 * i + j] = s.u[j];
    }
    pe[i] = s.position_error;
    re[i] = s.rotation_error;
    EXPECT_FALSE(std::isnan(s.rotation_error));  // a lambda always gets the angle
  });
  std::vector<double> written;
  for (const std::vector<double>& a : arrays.data)
    written.insert(written.end(), a.begin(), a.end());
  ASSERT_EQ(written.size(), expected.size());
  EXPECT_EQ(std::memcmp(written.data(), expected.data(), written.size() * sizeof(double)), 0);
}

TEST(SampleArrays, LeftOutArraysAreNotWrittenAndTheRestIsUnchanged) {
  const PitchLoop<double> loop;
  const SimulationOptions<double> o = options(3.0);
  Arrays<double> all(o.samples());
  run(loop, o, all.writer());
  // Subsets that leave rotation_error out, and some that keep it.
  for (const unsigned keep : {0x001u, 0x081u, 0x003u, 0x0FFu, 0x100u, 0x155u, 0x0AAu}) {
    Arrays<double> some(o.samples());
    EXPECT_EQ(run(loop, o, some.writer(keep)).samples, o.samples());
    for (int k = 0; k < kSampleFieldCount; ++k) {
      if ((keep >> k) & 1u) {
        EXPECT_EQ(some.data[k], all.data[k]) << kSampleFields<double>[k].name << " keep " << keep;
      } else {
        for (double v : some.data[k]) ASSERT_EQ(v, -7.0) << kSampleFields<double>[k].name;
      }
    }
  }
}

/// A recorder that declares it does not read the rotation error.
struct WithoutAngle {
  std::vector<double>* angles;
  void operator()(std::int64_t, const Sample<double>& s) const {
    angles->push_back(s.rotation_error);
  }
  [[nodiscard]] bool records_rotation_error() const noexcept { return false; }
};

TEST(SampleArrays, ARecorderThatDeclaresTheAngleUnusedGetsNaN) {
  const SimulationOptions<double> o = options(0.5);
  std::vector<double> angles;
  run(Helix<double>(), o, WithoutAngle{&angles});
  ASSERT_EQ(static_cast<std::int64_t>(angles.size()), o.samples());
  for (double a : angles) EXPECT_TRUE(std::isnan(a));
  EXPECT_FALSE(detail::records_rotation_error(WithoutAngle{&angles}));
  EXPECT_TRUE(detail::records_rotation_error([](std::int64_t, const Sample<double>&) {}));
  Arrays<double> arrays(1);
  EXPECT_TRUE(detail::records_rotation_error(arrays.writer()));
  EXPECT_FALSE(detail::records_rotation_error(arrays.writer(0x0FFu)));
}

TEST(SampleArrays, FillNanTouchesOnlyTheRangeOfTheArraysItHas) {
  Arrays<double> arrays(5);
  const SampleArrays<double> w = arrays.writer(0x1F5u);  // all but p and V
  w.fill_nan(2, 4);
  for (int k = 0; k < kSampleFieldCount; ++k) {
    const int width = kSampleFields<double>[k].width;
    const bool kept = (0x1F5u >> k) & 1u;
    for (int i = 0; i < 5; ++i) {
      for (int j = 0; j < width; ++j) {
        const double v = arrays.data[k][static_cast<std::size_t>(width * i + j)];
        if (kept && i >= 2 && i < 4)
          EXPECT_TRUE(std::isnan(v)) << kSampleFields<double>[k].name;
        else
          EXPECT_EQ(v, -7.0) << kSampleFields<double>[k].name;
      }
    }
  }
}

TEST(SampleArrays, RecordsAFloatRun) {
  const Vehicle<float> vehicle(odin_surrogate<float>());
  const Helix<float> helix;
  const SimulationOptions<float> o = options(2.0f);
  Arrays<float> arrays(o.samples());
  HierarchicalRise<float> c;
  State<float> x;
  x.p << 5, 0, 0;
  const SimulationOutcome<float> out =
      simulate(vehicle, c, helix, x, o, arrays.writer(0x181u));  // t and both errors
  ASSERT_EQ(out.samples, o.samples());
  EXPECT_FLOAT_EQ(arrays.data[0].back(), static_cast<float>(3 * (o.samples() - 1)) * 1e-3f);
  EXPECT_NEAR(arrays.data[7].front(), std::sqrt(29.0f), 1e-5f);  // |(5, 0, 0) - (0, 2, 0)|
  EXPECT_LT(arrays.data[7].back(), arrays.data[7].front());
  EXPECT_GE(arrays.data[8].front(), 0.0f);
  EXPECT_EQ(arrays.data[1].front(), -7.0f);
}

}  // namespace
}  // namespace auvtrack
