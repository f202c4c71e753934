#pragma once
// The two Eq. 4 tensors of a liquid bridge that are closed forms of its filling angles
// (docs/bridge-math.md, section 4), summed over the two wetted caps, lengths / R2:
//   mu_Ssw:   (pi R^3 / 3) [2 (1 - cos^3 d), (1 - cos d)^2 (2 + cos d)]
//   mu_Gamma: pi R^2 [sin 2d sin(d + theta), -sin^2 d cos(d + theta)]
// with R = 1/r, d = delta1 on the smaller sphere and R = 1, d = delta2 on the larger one.
// 1 - cos^3 d is written 2 (1 - cos d)(1 + cos d + cos^2 d) and 1 - cos d = 2 sin^2(d/2), without
// cancellation at the small filling angles of large suctions. The table generator stores these
// (tablegen/bridge_solver.cpp); the runtime evaluates them from interpolated filling angles as a
// check of the interpolated tensors (runtime/wet_coupling.cpp).
#include <cmath>
#include <numbers>

#include "common/bridge_properties.hpp"

namespace munsat {

// 1 - cos(d) without cancellation for small d.
inline double one_minus_cos(double d) {
  const double s = std::sin(0.5 * d);
  return 2.0 * s * s;
}

struct ClosedFormTensors {
  AxialTensor mu_Ssw;    // / R2^3
  AxialTensor mu_Gamma;  // / R2^2
};

// radius1 = R1/R2 = 1/r; delta1, delta2 and theta in radians.
inline ClosedFormTensors closed_form_tensors(double radius1, double delta1, double delta2, double theta) {
  constexpr double pi = std::numbers::pi;
  ClosedFormTensors t;
  const auto add_cap = [&](double radius, double d) {
    const double om = one_minus_cos(d), c = std::cos(d);
    const double k = pi / 3.0 * radius * radius * radius;
    t.mu_Ssw.axial += k * 2.0 * om * (1.0 + c + c * c);
    t.mu_Ssw.transverse += k * om * om * (2.0 + c);
  };
  add_cap(radius1, delta1);
  add_cap(1.0, delta2);
  const auto add_line = [&](double radius, double d) {
    const double k = pi * radius * radius;
    const double s = std::sin(d);
    t.mu_Gamma.axial += k * std::sin(2.0 * d) * std::sin(d + theta);
    t.mu_Gamma.transverse -= k * s * s * std::cos(d + theta);
  };
  add_line(radius1, delta1);
  add_line(1.0, delta2);
  return t;
}

}  // namespace munsat
