// The controller contract (controller.hpp) and the registry (registry.hpp): every registered
// controller satisfies the trait, types that break it are rejected, internal_state() holds
// exactly the state the accessors expose, and step_contract() commits only finite proposals.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>

#include "auvtrack/controller.hpp"
#include "auvtrack/registry.hpp"

namespace auvtrack {
namespace {

// Types that break one clause of the contract each.
struct NoScalar {
  static constexpr int kInternalSize = 0;
  Vector6<double> step(double, const State<double>&, const Reference<double>&, double) noexcept;
  Fault fault() const noexcept;
  void reset() noexcept;
  Eigen::Matrix<double, 0, 1> internal_state() const noexcept;
};
struct ThrowingStep {
  using Scalar = double;
  static constexpr int kInternalSize = 0;
  Vector6<double> step(double, const State<double>&, const Reference<double>&, double);
  Fault fault() const noexcept;
  void reset() noexcept;
  Eigen::Matrix<double, 0, 1> internal_state() const noexcept;
};
struct WrongOutput {
  using Scalar = double;
  static constexpr int kInternalSize = 0;
  Vector3<double> step(double, const State<double>&, const Reference<double>&, double) noexcept;
  Fault fault() const noexcept;
  void reset() noexcept;
  Eigen::Matrix<double, 0, 1> internal_state() const noexcept;
};
struct NoInternalState {
  using Scalar = double;
  static constexpr int kInternalSize = 0;
  Vector6<double> step(double, const State<double>&, const Reference<double>&, double) noexcept;
  Fault fault() const noexcept;
  void reset() noexcept;
};
struct WrongInternalSize {
  using Scalar = double;
  static constexpr int kInternalSize = 3;
  Vector6<double> step(double, const State<double>&, const Reference<double>&, double) noexcept;
  Fault fault() const noexcept;
  void reset() noexcept;
  Eigen::Matrix<double, 2, 1> internal_state() const noexcept;
};
struct Stateless {
  using Scalar = float;
  static constexpr int kInternalSize = 0;
  Vector6<float> step(float, const State<float>&, const Reference<float>&, float) noexcept;
  Fault fault() const noexcept;
  void reset() noexcept;
  Eigen::Matrix<float, 0, 1> internal_state() const noexcept;
};

static_assert(!is_controller_v<NoScalar>);
static_assert(!is_controller_v<ThrowingStep>);
static_assert(!is_controller_v<WrongOutput>);
static_assert(!is_controller_v<NoInternalState>);
static_assert(!is_controller_v<WrongInternalSize>);
static_assert(is_controller_v<Stateless>);
static_assert(is_controller_v<HierarchicalRise<float>> && is_controller_v<EulerRise<double>>);
static_assert(registry::Controllers::size == registry::ControllerClasses<double>::size);

TEST(Registry, NamesAndKeysAreUniqueAndNonEmpty) {
  std::string names, keys;
  int n = 0;
  registry::for_each(registry::Controllers{}, [&](auto entry) {
    using E = decltype(entry);
    EXPECT_GT(std::strlen(E::name), 0u);
    EXPECT_GT(std::strlen(E::key), 0u);
    EXPECT_EQ(names.find(std::string("|") + E::name + "|"), std::string::npos) << E::name;
    EXPECT_EQ(keys.find(std::string("|") + E::key + "|"), std::string::npos) << E::key;
    names += std::string("|") + E::name + "|";
    keys += std::string("|") + E::key + "|";
    ++n;
  });
  EXPECT_EQ(n, static_cast<int>(registry::Controllers::size));
  EXPECT_GE(n, 4);
  int trajectories = 0;
  registry::for_each(registry::Trajectories{}, [&](auto) { ++trajectories; });
  EXPECT_GE(trajectories, 3);
}

State<double> offset_state() {
  State<double> x;
  x.R = so3::from_euler_zyx<double>(0.2, -0.3, 0.4);
  x.p << 1.5, -0.5, 0.25;
  x.V << 0.1, -0.2, 0.05, 0.02, -0.01, 0.03;
  return x;
}

TEST(Contract, InternalStateHoldsWhatTheAccessorsExpose) {
  const Helix<double> helix;
  const State<double> x = offset_state();
  HierarchicalAdaptive<double> a;
  HierarchicalRise<double> r;
  EulerAdaptive<double> ea;
  EulerRise<double> er;
  for (int k = 0; k < 4; ++k) {
    const double t = 1e-3 * k;
    (void)a.step(t, x, helix.at(t), 1e-3);
    (void)r.step(t, x, helix.at(t), 1e-3);
    (void)ea.step(t, x, helix.at(t), 1e-3);
    (void)er.step(t, x, helix.at(t), 1e-3);
  }
  EXPECT_EQ(a.internal_state(), a.theta());
  EXPECT_NE(a.theta(), Vector5<double>::Zero());
  const auto xea = ea.internal_state();
  EXPECT_EQ(Vector4<double>(xea.head<4>()), ea.theta());
  EXPECT_EQ(xea[4], ea.theta5());
  const auto xr = r.internal_state();
  EXPECT_EQ(Vector6<double>(xr.head<6>()), r.e0());
  EXPECT_EQ(Vector6<double>(xr.segment<6>(6)), r.integral());
  EXPECT_EQ(xr[12], r.sign_integral());
  EXPECT_EQ(xr[13], r.beta());
  const auto xe = er.internal_state();
  EXPECT_EQ(Vector6<double>(xe.head<6>()), er.e2_0());
  EXPECT_EQ(Vector6<double>(xe.tail<6>()), er.integral());
}

TEST(Contract, StepContractCommitsOnlyFiniteProposals) {
  const State<double> x;
  const Reference<double> ref;
  double committed = 1.0;
  Fault fault = Fault::none;
  const auto propose = [](double u0, double next, Fault f) {
    return [=]() noexcept {
      StepProposal<double, double> p;
      p.u.setConstant(u0);
      p.next = next;
      p.fault = f;
      return p;
    };
  };
  const auto commit = [&](double next) noexcept { committed = next; };
  Vector6<double> u =
      step_contract<double>(fault, 0.0, x, ref, 1e-3, propose(2.0, 3.0, Fault::none), commit);
  EXPECT_EQ(fault, Fault::none);
  EXPECT_EQ(u, Vector6<double>::Constant(2.0));
  EXPECT_EQ(committed, 3.0);
  const double inf = std::numeric_limits<double>::infinity();
  u = step_contract<double>(fault, 0.0, x, ref, 1e-3, propose(inf, 4.0, Fault::none), commit);
  EXPECT_EQ(fault, Fault::non_finite_output);
  EXPECT_EQ(u, Vector6<double>::Zero());
  u = step_contract<double>(fault, 0.0, x, ref, 1e-3, propose(1.0, inf, Fault::none), commit);
  EXPECT_EQ(fault, Fault::state_overflow);
  u = step_contract<double>(fault, 0.0, x, ref, 1e-3, propose(1.0, 5.0, Fault::euler_singularity),
                            commit);
  EXPECT_EQ(fault, Fault::euler_singularity);
  u = step_contract<double>(fault, 0.0, x, ref, -1.0, propose(1.0, 5.0, Fault::none), commit);
  EXPECT_EQ(fault, Fault::invalid_period);
  u = step_contract<double>(fault, std::nan(""), x, ref, 1e-3, propose(1.0, 5.0, Fault::none),
                            commit);
  EXPECT_EQ(fault, Fault::non_finite_input);
  EXPECT_EQ(u, Vector6<double>::Zero());
  EXPECT_EQ(committed, 3.0);  // no faulted step committed anything
}

// all_finite() (types.hpp) is what every step's finiteness checks use: the sum of x - x, which is
// 0 exactly when no coefficient is NaN or infinite. Checked against Eigen's allFinite() for each
// coefficient position and each kind of value, including the largest finite ones (where x - x
// is still exactly 0) and a mix of +inf and -inf (whose sum would be NaN too).
template <typename S>
void check_all_finite() {
  const S special[] = {std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity(),
                       -std::numeric_limits<S>::infinity()};
  const S ordinary[] = {S(0),
                        -S(0),
                        S(1),
                        -S(2.5),
                        std::numeric_limits<S>::max(),
                        std::numeric_limits<S>::lowest(),
                        std::numeric_limits<S>::denorm_min()};
  for (const S x : ordinary) {
    Eigen::Matrix<S, 6, 1> v = Eigen::Matrix<S, 6, 1>::Constant(x);
    EXPECT_TRUE(all_finite(v)) << x;
    for (int i = 0; i < 6; ++i) {
      for (const S bad : special) {
        Eigen::Matrix<S, 6, 1> w = v;
        w[i] = bad;
        EXPECT_FALSE(all_finite(w)) << i << " " << bad;
        EXPECT_EQ(all_finite(w), w.allFinite());
      }
    }
  }
  Matrix3<S> m = Matrix3<S>::Identity();
  m(2, 1) = std::numeric_limits<S>::infinity();
  m(0, 2) = -std::numeric_limits<S>::infinity();
  EXPECT_FALSE(all_finite(m));
  State<S> state;
  EXPECT_TRUE(state.finite());
  state.V[5] = std::numeric_limits<S>::quiet_NaN();
  EXPECT_FALSE(state.finite());
}

TEST(Contract, AllFiniteAgreesWithEigen) {
  check_all_finite<double>();
  check_all_finite<float>();
}

}  // namespace
}  // namespace auvtrack
