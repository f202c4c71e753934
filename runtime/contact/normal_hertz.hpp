#pragma once
// Normal law "hertz": Hertz's elastic spheres, F_n = 4/3 E* sqrt(R*) delta^(3/2) with
// R* = R1 R2 / (R1 + R2) and, for one material, E* = E / (2 (1 - nu^2)) (LIGGGHTS / LAMMPS
// "hertz/material"); no tensile force. Its tangent stiffness dF_n/d delta = 2 E* a, a = sqrt(R* delta)
// the contact radius, is what the Mindlin and rolling laws scale.
#include <array>
#include <cmath>

#include "runtime/contact/parameters.hpp"
#include "runtime/contact/select.hpp"

namespace munsat::runtime {

struct HertzNormal {
  static constexpr const char* name = "hertz";
  static constexpr ParamSpec kPoisson{"poisson", 0.25, -1.0, 0.5, false, false, "(-1, 0.5) (Poisson's ratio nu)"};
  static constexpr ParamSpec kDtOverlap{
      "dt_overlap", 0.01, 0.0, 0.5, false, true,
      "(0, 0.5]: the overlap delta / R* up to which the automatic time step is stable (Hertz stiffness grows as sqrt(delta))"};
  static constexpr std::array<ParamSpec, 2> params{kPoisson, kDtOverlap};

  double effective_modulus = 0.0;  // E* (Pa)
  double dt_overlap = 0.01;

  HertzNormal() = default;
  explicit HertzNormal(const MaterialValues& m)
      : effective_modulus(m.get("young") / (2.0 * (1.0 - m.get(kPoisson) * m.get(kPoisson)))),
        dt_overlap(m.get(kDtOverlap)) {}

  static double effective_radius(double ri, double rj) { return ri * rj / (ri + rj); }
  // 4/3 E* sqrt(R*) (N/m^1.5), the per-pair coefficient the neighbour list stores (Pairs::kn)
  double pair_coefficient(double ri, double rj) const {
    return 4.0 / 3.0 * effective_modulus * std::sqrt(effective_radius(ri, rj));
  }
  MUNSAT_ALWAYS_INLINE static double force(double coefficient, double delta) { return coefficient * delta * std::sqrt(delta); }
  // dF_n/d delta = 3/2 coefficient sqrt(delta) = 2 E* a
  MUNSAT_ALWAYS_INLINE static double stiffness(double coefficient, double delta) { return 1.5 * coefficient * std::sqrt(delta); }
  double critical_stiffness(double r_max) const {
    return stiffness(pair_coefficient(r_max, r_max), dt_overlap * effective_radius(r_max, r_max));
  }
};

}  // namespace munsat::runtime
