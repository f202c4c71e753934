#pragma once
// Closed-form capillary forces users pick instead of a table, in the table's scaling (R2 = 1,
// R1 = 1/r, F* = F/(2 pi gamma R2)), written from the published formulas. Unequal spheres use
// the harmonic radius R = 2 R1 R2/(R1 + R2) = 2/(1 + r), as YADE's ViscoelasticCapillarPM does.
//   willett_regression: Willett et al. 2000, Langmuir 16, appendix regression (F(V, S, theta)),
//                       as coded in YADE's ViscoelasticCapillarPM (Willett_numeric).
//                       Stated validity: theta <= 50 deg, 1e-5 <= V/R^3 <= 0.1 (Willett 2000).
//   willett_simple:     Willett et al. 2000 eq. 12: F = 2 pi R gamma cos(theta)/(1 + 2.1 S+ + 10 S+^2),
//                       S+ = (S/2)/sqrt(V/R). Stated for small bridges, theta <= ~40 deg.
//   rabinovich:         Rabinovich et al. 2005 (eqs. 19, 20, A3), equal spheres:
//                       F = 2 pi R gamma [cos(theta)/(1 + H/(2 d_sp)) + sin(alpha) sin(theta + alpha)].
//                       Stated for equal spheres (r = 1) and small filling angles.
#include <cmath>

namespace munsat::bench {

inline double harmonic_radius(double r) { return 2.0 / (1.0 + r); }

inline double willett_regression(double r, double theta_rad, double volume, double gap) {
  const double R = harmonic_radius(r);
  const double v = std::log(volume / (R * R * R));
  const double t1 = theta_rad, t2 = theta_rad * theta_rad;
  const double f1 = (-0.44507 + 0.050832 * t1 - 1.1466 * t2) + (-0.1119 - 0.000411 * t1 - 0.1490 * t2) * v +
                    (-0.012101 - 0.0036456 * t1 - 0.01255 * t2) * v * v +
                    (-0.0005 - 0.0003505 * t1 - 0.00029076 * t2) * v * v * v;
  const double f2 = (1.9222 - 0.57473 * t1 - 1.2918 * t2) + (-0.0668 - 0.1201 * t1 - 0.22574 * t2) * v +
                    (-0.0013375 - 0.0068988 * t1 - 0.01137 * t2) * v * v;
  const double f3 = (1.268 - 0.01396 * t1 - 0.23566 * t2) + (0.198 + 0.092 * t1 - 0.06418 * t2) * v +
                    (0.02232 + 0.02238 * t1 - 0.009853 * t2) * v * v +
                    (0.0008585 + 0.001318 * t1 - 0.00053 * t2) * v * v * v;
  const double f4 = (-0.010703 + 0.073776 * t1 - 0.34742 * t2) + (0.03345 + 0.04543 * t1 - 0.09056 * t2) * v +
                    (0.0018574 + 0.004456 * t1 - 0.006257 * t2) * v * v;
  const double sp = std::max(gap, 1e-300) / 2.0 / std::sqrt(volume / R);
  const double ls = std::log(sp);
  return std::exp(f1 - f2 * std::exp(f3 * ls + f4 * ls * ls)) * R;
}

inline double willett_simple(double r, double theta_rad, double volume, double gap) {
  const double R = harmonic_radius(r);
  const double sp = gap / 2.0 / std::sqrt(volume / R);
  return R * std::cos(theta_rad) / (1.0 + 2.1 * sp + 10.0 * sp * sp);
}

inline double rabinovich(double r, double theta_rad, double volume, double gap) {
  const double R = harmonic_radius(r);
  if (gap <= 0) return R * std::cos(theta_rad);
  const double root = std::sqrt(1.0 + 2.0 * volume / (3.14159265358979323846 * R * gap * gap));
  const double dsp = gap / 2.0 * (-1.0 + root);
  const double alpha = std::sqrt(gap / R * (-1.0 + root));
  return R * (std::cos(theta_rad) / (1.0 + gap / (2.0 * dsp)) + std::sin(alpha) * std::sin(theta_rad + alpha));
}

}  // namespace munsat::bench
