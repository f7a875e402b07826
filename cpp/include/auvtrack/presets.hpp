#pragma once
/// @file presets.hpp
/// The vehicle parameter sets that auvtrack ships, as compile-time C++ presets for firmware and
/// C++ users who cannot read the TOML files of python/auvtrack/data/vehicles/ at run time.
///
/// Each preset evaluates the same expressions, in the same order, as the Python loader
/// (auvtrack.vehicles.parameters_from_mapping) applies to the TOML file of the same name:
///   M = diag(m, m, m, inertia) + diag(added mass)   (r_g = 0 in all three sets),
///   W = m g,  B = W (neutral) or rho g volume.
/// So in double precision every entry equals the Python value bit for bit;
/// tests/cpp/test_presets.cpp parses the TOML files and checks that. All values are SI units, body
/// frame at the centre of gravity; the TOML files' comments give the sources and derivations.

#include "auvtrack/vehicle.hpp"

namespace auvtrack {

/// The ODIN surrogate (python/auvtrack/data/vehicles/odin.toml): a neutrally buoyant sphere of
/// radius 0.31 m and 125 kg, inertia (2/5) m r^2 = 4.8 kg m^2, potential-flow added mass
/// (64 kg, 0.5 kg m^2), linear damping 35 N s/m and 20 N m s/rad, quadratic damping 77 kg/m and
/// 5 kg m^2. Not a validated ODIN model: no such table is publicly available.
template <typename S>
[[nodiscard]] inline VehicleParameters<S> odin_surrogate() noexcept {
  const S m = S(125), g = S(9.81);
  VehicleParameters<S> p;
  p.M.diagonal() << m + S(64), m + S(64), m + S(64), S(4.8) + S(0.5), S(4.8) + S(0.5),
      S(4.8) + S(0.5);
  p.D_linear.diagonal() << S(35), S(35), S(35), S(20), S(20), S(20);
  p.D_quadratic << S(77), S(77), S(77), S(5), S(5), S(5);
  p.W = m * g;
  p.B = p.W;  // neutral = true
  return p;
}

/// The generic fully actuated vehicle of Fjellstad & Fossen, "Quaternion feedback regulation of
/// underwater vehicles", IEEE CCA 1994 (python/auvtrack/data/vehicles/fossen1994.toml):
/// M = diag(215, 265, 265, 40, 80, 80) (rigid body plus added mass, as the paper gives it),
/// D_l = diag(70, 100, 200, 30, 50, 50), D_q = (100, 200, 50, 50, 100, 100), m = 185 kg,
/// g = 9.8 m/s^2, neutrally buoyant.
template <typename S>
[[nodiscard]] inline VehicleParameters<S> fossen1994() noexcept {
  VehicleParameters<S> p;
  p.M.diagonal() << S(215), S(265), S(265), S(40), S(80), S(80);
  p.D_linear.diagonal() << S(70), S(100), S(200), S(30), S(50), S(50);
  p.D_quadratic << S(100), S(200), S(50), S(50), S(100), S(100);
  p.W = S(185) * S(9.8);
  p.B = p.W;  // neutral = true
  return p;
}

/// BlueROV2 Heavy after von Benzon et al., J. Mar. Sci. Eng. 10:1898, 2022
/// (python/auvtrack/data/vehicles/bluerov2_heavy.toml): m = 13.5 kg, I = diag(0.26, 0.23, 0.37),
/// added mass (6.3567, 7.1206, 18.6863, 0.1858, 0.1348, 0.2215), D_l = (13.7, 0, 33, 0, 0.8, 0),
/// D_q = (141, 217, 190, 1.192, 0.470, 1.5), B = rho g volume with rho = 1000 kg/m^3,
/// g = 9.81 m/s^2, volume 0.0134 m^3 (B = 131.45 N < W = 132.44 N: about 1 N heavy in water),
/// r_b = (0, 0, -0.01) m.
template <typename S>
[[nodiscard]] inline VehicleParameters<S> bluerov2_heavy() noexcept {
  const S m = S(13.5), g = S(9.81);
  VehicleParameters<S> p;
  p.M.diagonal() << m + S(6.3567), m + S(7.1206), m + S(18.6863), S(0.26) + S(0.1858),
      S(0.23) + S(0.1348), S(0.37) + S(0.2215);
  p.D_linear.diagonal() << S(13.7), S(0), S(33.0), S(0), S(0.8), S(0);
  p.D_quadratic << S(141.0), S(217.0), S(190.0), S(1.192), S(0.470), S(1.500);
  p.W = m * g;
  p.B = S(1000) * g * S(0.0134);
  p.r_b = Vector3<S>(S(0), S(0), S(-0.01));
  return p;
}

}  // namespace auvtrack
