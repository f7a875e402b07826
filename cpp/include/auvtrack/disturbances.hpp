#pragma once
/// @file disturbances.hpp
/// What the paper's simulations leave out, as deterministic models for robustness studies:
///
/// - an ocean current v_c in the world (NED) frame, constant or slowly varying (a first-order
///   Gauss-Markov process); it enters the plant through the relative velocity (plant.hpp);
/// - an additive disturbance wrench d(t) in the body frame, the d of eq. (3): constant plus
///   sinusoids plus a Gauss-Markov part;
/// - sensor noise on the pose and the velocity that the controller sees;
/// - model mismatch: the plant's parameters scaled from the nominal ones (the model-free
///   controllers never see them).
///
/// Every random draw comes from a generator the caller passes in (any full-range 64-bit
/// UniformRandomBitGenerator, e.g. std::mt19937_64, whose output the C++ standard fixes), and
/// the normal variates are produced by normal_random.hpp's ziggurat with literal tables rather
/// than std::normal_distribution, whose algorithm differs between standard libraries: the same
/// seed gives the same run on every platform. (Versions before issue 16 used Box-Muller, so their
/// seeds give other, equally distributed runs.) Nothing here allocates or throws in a step.

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "auvtrack/normal_random.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/vehicle.hpp"

namespace auvtrack {

namespace detail {

/// A vector of independent standard normal variates, entry i the i-th variate drawn from gen in
/// index order (normal_random.hpp's ziggurat in the scalar S: one 64-bit draw per entry on its
/// fast path). Until issue 16 these came from Box-Muller pairs; the ziggurat (a quarter of
/// the instructions per variate besides the generator's, no sine, cosine or logarithm on its fast
/// path) means that a seed gives a different, equally distributed random stream from earlier
/// versions (docs/scenarios.md).
template <typename S, int Dim, class Gen>
[[nodiscard]] inline Eigen::Matrix<S, Dim, 1> standard_normal_vector(Gen& gen) noexcept {
  Eigen::Matrix<S, Dim, 1> n;
  for (int i = 0; i < Dim; ++i) n[i] = standard_normal<S>(gen);
  return n;
}

/// exp(w) for a rotation vector w (rad), as so3::exp, with the coefficients a = sin(theta) / theta
/// and b = (1 - cos theta) / theta^2 of exp(w) = I + a s(w) + b s(w)^2 taken from their Taylor
/// series when theta = |w| < 0.1 (the terms kept reach theta^8; the first left out is below
/// 3e-18 relative): the attitude noise of a sensor is a small angle, and this is its cost at
/// every control step without the two sines of so3::exp.
template <typename S>
[[nodiscard]] inline Matrix3<S> noise_rotation(const Vector3<S>& w) noexcept {
  const S t2 = w.squaredNorm();
  if (!(t2 < S(0.01))) return so3::exp<S>(w);
  // Horner forms of 1 - t2/6 + t2^2/120 - t2^3/5040 + t2^4/362880 and
  // 1/2 - t2/24 + t2^2/720 - t2^3/40320 + t2^4/3628800 (t2 = theta^2).
  const S a =
      S(1) - t2 * S(1.0 / 6) *
                 (S(1) - t2 * S(1.0 / 20) * (S(1) - t2 * S(1.0 / 42) * (S(1) - t2 * S(1.0 / 72))));
  const S b = S(0.5) -
              t2 * S(1.0 / 24) *
                  (S(1) - t2 * S(1.0 / 30) * (S(1) - t2 * S(1.0 / 56) * (S(1) - t2 * S(1.0 / 90))));
  const Matrix3<S> W = so3::hat<S>(w);
  return Matrix3<S>::Identity() + a * W + b * W * W;
}

}  // namespace detail

/// A stationary first-order Gauss-Markov process of dimension Dim:
///   x' = -(x - mean) / T + w,   w white, stationary standard deviation sigma per component.
/// Sampled exactly over a step h (Fossen 2011, Sec. 8.3, current as a 1st-order process):
///   x_{k+1} = mean + a (x_k - mean) + sigma sqrt(1 - a^2) n_k,   a = exp(-h / T),  n_k ~ N(0, I).
/// With sigma = 0 it stays at its initial value x_0 relaxing to the mean (constant if x_0 = mean).
template <typename S, int Dim>
class GaussMarkov {
 public:
  using Vector = Eigen::Matrix<S, Dim, 1>;

  GaussMarkov() noexcept = default;
  /// mean and sigma (>= 0) per component; T > 0 in s (ignored when sigma = 0 and x_0 = mean).
  GaussMarkov(const Vector& mean, const Vector& sigma, S time_constant) noexcept
      : mean_(mean),
        sigma_(sigma),
        T_(time_constant),
        x_(mean),
        random_((sigma.array() > S(0)).any()) {}

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (!mean_.allFinite()) return "the mean must be finite";
    if (!sigma_.allFinite() || (sigma_.array() < S(0)).any())
      return "sigma must be finite and >= 0";
    if ((sigma_.array() > S(0)).any() && !(T_ > S(0) && std::isfinite(T_)))
      return "time_constant must be finite and > 0 when sigma > 0";
    return nullptr;
  }

  /// Restarts the process at x0.
  void reset(const Vector& x0) noexcept { x_ = x0; }
  /// Restarts the process at the mean.
  void reset() noexcept { x_ = mean_; }

  /// Whether the process is random (some sigma > 0).
  [[nodiscard]] bool random() const noexcept { return random_; }

  /// Advances by h seconds. Draws Dim normals from gen when random(), none otherwise.
  /// a = exp(-h / T) and sqrt(1 - a^2) are formed when h differs from the previous call's h and
  /// kept otherwise: a closed loop steps with one h, so they cost one exp per run, not per step
  /// (the same numbers as forming them every time).
  template <class Gen>
  void step(S h, Gen& gen) noexcept {
    if (!(T_ > S(0))) return;  // no dynamics configured: stays where it is
    if (!(h == h_)) {
      h_ = h;
      a_ = std::exp(-h / T_);
      b_ = std::sqrt(std::fmax(S(0), S(1) - a_ * a_));
    }
    x_ = mean_ + a_ * (x_ - mean_);
    if (random_) x_ += b_ * sigma_.cwiseProduct(detail::standard_normal_vector<S, Dim>(gen));
  }

  /// The current value.
  [[nodiscard]] const Vector& value() const noexcept { return x_; }
  [[nodiscard]] const Vector& mean() const noexcept { return mean_; }
  [[nodiscard]] const Vector& sigma() const noexcept { return sigma_; }
  [[nodiscard]] S time_constant() const noexcept { return T_; }

 private:
  Vector mean_ = Vector::Zero(), sigma_ = Vector::Zero();
  S T_ = S(0);
  Vector x_ = Vector::Zero();
  bool random_ = false;  ///< some sigma > 0 (sigma is fixed at construction)
  // The step's coefficients for the last h (h_ is NaN until the first step: never equal).
  S h_ = std::numeric_limits<S>::quiet_NaN(), a_ = S(0), b_ = S(0);
};

/// An ocean current: velocity of the water in the world (NED) frame, m/s. Constant when
/// sigma = 0, otherwise a Gauss-Markov process about `mean` with time constant T (s). The
/// current is irrotational, and within one plant step it is held constant (plant.hpp).
template <typename S>
struct CurrentParameters {
  Vector3<S> mean = Vector3<S>::Zero();   ///< mean world-frame current, m/s
  Vector3<S> sigma = Vector3<S>::Zero();  ///< stationary standard deviation per axis, m/s
  S time_constant = S(0);                 ///< correlation time T, s (> 0 when sigma > 0)

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (!mean.allFinite()) return "current mean must be finite";
    if (!sigma.allFinite() || (sigma.array() < S(0)).any())
      return "current sigma must be finite and >= 0";
    if ((sigma.array() > S(0)).any() && !(time_constant > S(0) && std::isfinite(time_constant)))
      return "current time_constant must be finite and > 0 when sigma > 0";
    return nullptr;
  }
  /// The process, started at the mean.
  [[nodiscard]] GaussMarkov<S, 3> process() const noexcept { return {mean, sigma, time_constant}; }
};

/// An additive disturbance wrench in the body frame, the d of eq. (3)
/// (M V' + C V + D V + G + d = u): per component i,
///   d_i(t) = constant_i + amplitude_i sin(frequency_i t + phase_i) + x_i(t),
/// with x a zero-mean Gauss-Markov process of standard deviation sigma_i and time constant T.
/// Units: N for forces, N m for torques, rad/s and rad for frequency and phase.
template <typename S>
struct WrenchDisturbanceParameters {
  Vector6<S> constant = Vector6<S>::Zero();
  Vector6<S> amplitude = Vector6<S>::Zero();
  Vector6<S> frequency = Vector6<S>::Zero();
  Vector6<S> phase = Vector6<S>::Zero();
  Vector6<S> sigma = Vector6<S>::Zero();
  S time_constant = S(0);

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (!constant.allFinite() || !amplitude.allFinite() || !frequency.allFinite() ||
        !phase.allFinite())
      return "disturbance constant, amplitude, frequency and phase must be finite";
    if (!sigma.allFinite() || (sigma.array() < S(0)).any())
      return "disturbance sigma must be finite and >= 0";
    if ((sigma.array() > S(0)).any() && !(time_constant > S(0) && std::isfinite(time_constant)))
      return "disturbance time_constant must be finite and > 0 when sigma > 0";
    return nullptr;
  }

  /// The deterministic part constant + amplitude sin(frequency t + phase) at time t (s).
  [[nodiscard]] Vector6<S> deterministic(S t) const noexcept {
    Vector6<S> d = constant;
    for (int i = 0; i < 6; ++i)
      if (amplitude[i] != S(0)) d[i] += amplitude[i] * std::sin(frequency[i] * t + phase[i]);
    return d;
  }
  /// The random part, started at zero.
  [[nodiscard]] GaussMarkov<S, 6> process() const noexcept {
    return {Vector6<S>::Zero(), sigma, time_constant};
  }
};

/// White Gaussian noise on what the controller measures (standard deviations, >= 0):
///   p_m = p + n_p,  R_m = R exp(n_R),  v_m = v + n_v,  w_m = w + n_w,
/// with n_R a body-frame rotation vector (rad); every n is N(0, sigma^2 I_3).
template <typename S>
struct SensorNoise {
  S position = S(0);          ///< m
  S attitude = S(0);          ///< rad
  S linear_velocity = S(0);   ///< m/s
  S angular_velocity = S(0);  ///< rad/s

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    for (S s : {position, attitude, linear_velocity, angular_velocity})
      if (!std::isfinite(s) || s < S(0))
        return "sensor noise standard deviations must be finite and >= 0";
    return nullptr;
  }
  /// Whether any standard deviation is positive.
  [[nodiscard]] bool any() const noexcept {
    return position > S(0) || attitude > S(0) || linear_velocity > S(0) || angular_velocity > S(0);
  }

  /// The measured state. Draws 12 normals (position, attitude, v, w, in that order) when any()
  /// and none otherwise, so a noise-free run consumes no random numbers.
  template <class Gen>
  [[nodiscard]] State<S> measure(const State<S>& x, Gen& gen) const noexcept {
    if (!any()) return x;
    const Eigen::Matrix<S, 12, 1> n = detail::standard_normal_vector<S, 12>(gen);
    State<S> m = x;
    m.p += position * n.template segment<3>(0);
    m.R = x.R * detail::noise_rotation<S>(Vector3<S>(attitude * n.template segment<3>(3)));
    m.V.template head<3>() += linear_velocity * n.template segment<3>(6);
    m.V.template tail<3>() += angular_velocity * n.template segment<3>(9);
    return m;
  }
};

/// Model mismatch: factors (> 0) that turn the nominal parameters into the plant's.
///   M' = Sigma_M M Sigma_M,  D_l' = Sigma_D D_l Sigma_D,  Sigma = diag(sqrt(factor)),
/// so diagonal entries are multiplied by the factor, symmetry, positive definiteness and
/// dissipativity are kept; D_q' = factor_q .* D_q; W' = weight W; B' = buoyancy B.
template <typename S>
struct ParameterScaling {
  Vector6<S> inertia = Vector6<S>::Ones();
  Vector6<S> damping_linear = Vector6<S>::Ones();
  Vector6<S> damping_quadratic = Vector6<S>::Ones();
  S weight = S(1);
  S buoyancy = S(1);

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (!inertia.allFinite() || !(inertia.array() > S(0)).all())
      return "inertia factors must be finite and > 0";
    if (!damping_linear.allFinite() || !(damping_linear.array() > S(0)).all())
      return "damping_linear factors must be finite and > 0";
    if (!damping_quadratic.allFinite() || !(damping_quadratic.array() > S(0)).all())
      return "damping_quadratic factors must be finite and > 0";
    if (!(weight > S(0)) || !std::isfinite(weight)) return "weight factor must be finite and > 0";
    if (!(buoyancy > S(0)) || !std::isfinite(buoyancy))
      return "buoyancy factor must be finite and > 0";
    return nullptr;
  }

  /// The scaled parameters (valid whenever the nominal ones and the factors are).
  [[nodiscard]] VehicleParameters<S> apply(const VehicleParameters<S>& nominal) const noexcept {
    VehicleParameters<S> p = nominal;
    const Vector6<S> sm = inertia.cwiseSqrt(), sd = damping_linear.cwiseSqrt();
    p.M = sm.asDiagonal() * nominal.M * sm.asDiagonal();
    p.D_linear = sd.asDiagonal() * nominal.D_linear * sd.asDiagonal();
    p.D_quadratic = nominal.D_quadratic.cwiseProduct(damping_quadratic);
    p.W = nominal.W * weight;
    p.B = nominal.B * buoyancy;
    return p;
  }
};

}  // namespace auvtrack
