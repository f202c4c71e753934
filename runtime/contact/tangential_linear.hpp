#pragma once
// Tangential law "linear": an incremental linear shear spring, F_s -= k_s v_t dt with
// k_s = stiffness_ratio * k_n (k_n the normal law's tangent stiffness dF_n/d delta), capped by
// Coulomb, |F_s| <= tan(phi) F_n (YADE Law2_ScGeom_FrictPhys_CundallStrack).
// History: the shear force F_s on j (N), three components (Pairs::shear), which the kernel turns
// with the contact as the normal rotates before calling update().
#include <array>
#include <cmath>

#include "runtime/contact/parameters.hpp"
#include "runtime/contact/select.hpp"

namespace munsat::runtime {

struct LinearTangential {
  static constexpr const char* name = "linear";
  static constexpr ParamSpec kStiffnessRatio{"stiffness_ratio", 0.25, 0.0, 1.0, true, true,
                                             "[0, 1] (k_s/k_n)"};
  static constexpr std::array<ParamSpec, 1> params{kStiffnessRatio};

  double ratio = 0.25;   // k_s / k_n (YADE FrictMat "poisson" default 0.25)
  static constexpr bool history_is_force = true;  // the history is the shear force itself
  double tan_phi = 0.0;  // set per stage (compaction friction may differ)

  LinearTangential() = default;
  explicit LinearTangential(const MaterialValues& m) : ratio(m.get(kStiffnessRatio)) {}

  // Updates the history h (= F_s) and returns the shear force in f; true when sliding (the Coulomb
  // cap was active). Branch-free: the kernel runs it over blocks of contacts in SIMD lanes.
  MUNSAT_ALWAYS_INLINE bool update(double kn, double vtx, double vty, double vtz, double dt, double fn, double& hx, double& hy,
              double& hz, double& fx, double& fy, double& fz) const {
    const double ks = ratio * kn;
    hx -= ks * vtx * dt;
    hy -= ks * vty * dt;
    hz -= ks * vtz * dt;
    const double maxfs = fn * tan_phi;
    const double fs2 = hx * hx + hy * hy + hz * hz;
    // sliding implies fs2 > maxfs^2 >= 0, so the scale is maxfs / |F_s|; otherwise it is 1.0, and
    // x * 1.0 == x bitwise (the root and the quotient are evaluated in every case, used only when
    // sliding, fs2 > 0)
    const bool slide = fs2 > maxfs * maxfs;
    const double q = maxfs / std::sqrt(fs2);
    const double s = select(slide, q, 1.0);
    hx *= s; hy *= s; hz *= s;
    fx = hx; fy = hy; fz = hz;
    return slide;
  }
  // the shear stiffness for a normal stiffness kn (critical time step)
  double critical_stiffness(double kn) const { return ratio * kn; }
};

}  // namespace munsat::runtime
