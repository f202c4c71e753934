#pragma once
// Normal law "linear": a linear spring k_n = 2 E R1 R2 / (R1 + R2) (YADE FrictPhys with one
// material), F_n = k_n delta; no tensile force (the kernel calls it only for delta > 0).
#include <array>

#include "runtime/contact/parameters.hpp"
#include "runtime/contact/select.hpp"

namespace munsat::runtime {

struct LinearNormal {
  static constexpr const char* name = "linear";
  static constexpr std::array<ParamSpec, 0> params{};  // reads the shared material.young only

  double young = 1e8;  // E (Pa)

  LinearNormal() = default;
  explicit LinearNormal(const MaterialValues& m) : young(m.get("young")) {}

  // k_n (N/m), the per-pair coefficient the neighbour list stores (Pairs::kn)
  static double stiffness_of(double young, double ri, double rj) { return 2.0 * young * ri * rj / (ri + rj); }
  double pair_coefficient(double ri, double rj) const { return stiffness_of(young, ri, rj); }
  MUNSAT_ALWAYS_INLINE static double force(double kn, double delta) { return kn * delta; }
  // dF_n/d delta
  MUNSAT_ALWAYS_INLINE static double stiffness(double kn, double /*delta*/) { return kn; }
  // the largest stiffness a pair of the scene can have (critical time step): two spheres of r_max
  double critical_stiffness(double r_max) const { return stiffness_of(young, r_max, r_max); }
};

}  // namespace munsat::runtime
