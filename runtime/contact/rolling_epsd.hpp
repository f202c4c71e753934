#pragma once
// Rolling law "epsd": the elastic-plastic rolling spring used for sands (Iwashita & Oda 1998;
// Ai, Chen, Rotter & Ooi 2011, model C without its dashpot; Wensrich & Katterfeld 2012). A moment
// M_r on sphere i (-M_r on j) grows with the relative rolling rotation,
//   M_r -= k_r omega_t dt,  omega_t the part of w_i - w_j normal to n,
//   k_r = 2.25 mu_r^2 R_r^2 k_n  (k_n the normal law's tangent stiffness, R_r = R1 R2 / (R1 + R2)),
// and is capped at |M_r| <= mu_r R_r F_n (full mobilisation: a constant moment opposing the
// rolling). Damping comes from the integrator's local damping, as for every other law here.
// History: M_r (N m), three components (Pairs::rolling), turned with the contact by the kernel
// like the shear history and kept in the contact's tangent plane.
#include <array>
#include <cmath>

#include "runtime/contact/parameters.hpp"
#include "runtime/contact/select.hpp"

namespace munsat::runtime {

struct EpsdRolling {
  static constexpr const char* name = "epsd";
  static constexpr bool active = true;
  static constexpr ParamSpec kRollingFriction{"rolling_friction", 0.1, 0.0, 1.0, true, true,
                                              "[0, 1] (mu_r, rolling friction coefficient, dimensionless)"};
  static constexpr std::array<ParamSpec, 1> params{kRollingFriction};

  double mu_r = 0.1;

  EpsdRolling() = default;
  explicit EpsdRolling(const MaterialValues& m) : mu_r(m.get(kRollingFriction)) {}

  static double rolling_radius(double ri, double rj) { return ri * rj / (ri + rj); }
  double spring_stiffness(double kn, double r_roll) const { return 2.25 * mu_r * mu_r * r_roll * r_roll * kn; }
  // Updates the moment m on i from the relative angular velocity w = w_i - w_j (rad/s), the unit
  // normal n, the normal force fn and the normal stiffness kn; true when the moment is at its cap.
  MUNSAT_ALWAYS_INLINE bool update(double kn, double r_roll, double wx, double wy, double wz, double nx, double ny, double nz,
              double dt, double fn, double& mx, double& my, double& mz) const {
    const double wn = wx * nx + wy * ny + wz * nz;
    const double kr_dt = spring_stiffness(kn, r_roll) * dt;
    const double mn = mx * nx + my * ny + mz * nz;  // the twist part the rotation left: removed
    mx -= mn * nx + kr_dt * (wx - wn * nx);
    my -= mn * ny + kr_dt * (wy - wn * ny);
    mz -= mn * nz + kr_dt * (wz - wn * nz);
    const double max_m = mu_r * r_roll * fn;
    const double m2 = mx * mx + my * my + mz * mz;
    const bool full = m2 > max_m * max_m;
    const double s = select(full, max_m / std::sqrt(m2), 1.0);
    mx *= s; my *= s; mz *= s;
    return full;
  }
  double critical_stiffness(double kn, double r_roll) const { return spring_stiffness(kn, r_roll); }
  // its history in checkpoints (runtime/checkpoint.cpp)
  template <class A, class P>
  static void checkpoint_fields(A& a, P& pairs) {
    for (int d = 0; d < 3; ++d) a.vec(pairs.rolling[d]);
  }
};

}  // namespace munsat::runtime
