#pragma once
// YADE's dimensionless scaling for a bridge between spheres R1 <= R2 (docs/bridge-math.md, section 1):
// lengths / R2, r = R2/R1 >= 1, u* = u_c R2/gamma, F* = F/(2 pi gamma R2), V* = V/R2^3,
// areas / R2^2, energies / (gamma R2^2).
#include <algorithm>
#include <numbers>

namespace munsat::scaling {

struct PairScale {
  double larger_radius_m;   // R2 (m)
  double smaller_radius_m;  // R1 (m)
  double radius_ratio() const { return larger_radius_m / smaller_radius_m; }
};

inline PairScale pair_scale(double radius_a_m, double radius_b_m) {
  return {std::max(radius_a_m, radius_b_m), std::min(radius_a_m, radius_b_m)};
}

// u* from the capillary pressure u_c (Pa), surface tension gamma (N/m) and R2 (m).
inline double dimensionless_suction(double capillary_pressure_pa, double surface_tension_n_per_m,
                                    double larger_radius_m) {
  return capillary_pressure_pa * larger_radius_m / surface_tension_n_per_m;
}

inline double force_newton(double force_star, double surface_tension_n_per_m, double larger_radius_m) {
  return 2.0 * std::numbers::pi * surface_tension_n_per_m * larger_radius_m * force_star;
}

inline double volume_m3(double volume_star, double larger_radius_m) {
  return volume_star * larger_radius_m * larger_radius_m * larger_radius_m;
}

inline double length_m(double length_star, double larger_radius_m) { return length_star * larger_radius_m; }

inline double area_m2(double area_star, double larger_radius_m) {
  return area_star * larger_radius_m * larger_radius_m;
}

}  // namespace munsat::scaling
