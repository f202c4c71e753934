#pragma once
// Tangential law "mindlin": Mindlin's no-slip tangential stiffness k_t = 8 G* a (a = sqrt(R* delta)
// the contact radius, G* = G / (2 (2 - nu)) for one material, G = E / (2 (1 + nu))) on the
// tangential displacement accumulated since the contact formed, F_s = -k_t xi, capped by Coulomb,
// |F_s| <= tan(phi) F_n, where xi is shortened to the cap (LIGGGHTS "tangential history", LAMMPS
// GRANULAR "mindlin"). With Hertz's tangent stiffness k_n = 2 E* a, k_t = kappa k_n with
// kappa = 4 G*/E* = 2 (1 - nu) / (2 - nu), the form used here, valid for any normal law.
// History: xi (m), the tangential displacement of j's contact point relative to i's, three
// components (Pairs::shear), turned with the contact by the kernel like a shear force.
#include <array>
#include <cmath>

#include "runtime/contact/normal_hertz.hpp"
#include "runtime/contact/parameters.hpp"
#include "runtime/contact/select.hpp"

namespace munsat::runtime {

struct MindlinTangential {
  static constexpr const char* name = "mindlin";
  static constexpr std::array<ParamSpec, 1> params{HertzNormal::kPoisson};

  double kappa = 2.0 * 0.75 / 1.75;  // k_t / k_n
  static constexpr bool history_is_force = false;  // the history is a displacement
  double tan_phi = 0.0;              // set per stage

  MindlinTangential() = default;
  explicit MindlinTangential(const MaterialValues& m) {
    const double nu = m.get(HertzNormal::kPoisson);
    kappa = 2.0 * (1.0 - nu) / (2.0 - nu);
  }

  // Updates the history xi and returns the shear force on j in f; true when sliding.
  MUNSAT_ALWAYS_INLINE bool update(double kn, double vtx, double vty, double vtz, double dt, double fn, double& hx, double& hy,
              double& hz, double& fx, double& fy, double& fz) const {
    const double kt = kappa * kn;
    hx += vtx * dt;
    hy += vty * dt;
    hz += vtz * dt;
    fx = -kt * hx; fy = -kt * hy; fz = -kt * hz;
    const double maxfs = fn * tan_phi;
    const double fs2 = fx * fx + fy * fy + fz * fz;
    const bool slide = fs2 > maxfs * maxfs;
    const double q = maxfs / std::sqrt(fs2);
    const double s = select(slide, q, 1.0);  // see LinearTangential::update
    fx *= s; fy *= s; fz *= s;
    hx *= s; hy *= s; hz *= s;  // xi = -F_s / k_t at the cap
    return slide;
  }
  double critical_stiffness(double kn) const { return kappa * kn; }
};

}  // namespace munsat::runtime
