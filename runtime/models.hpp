#pragma once
// Contact sub-models, composed LAMMPS-GRANULAR style by ContactModel<Normal, Tangential, Capillary>.
// Everything here is inline and resolved at compile time: the hot loop in engine.cpp is a
// template over the model type, so there is no virtual call per contact per step.
//
// Conventions (YADE's ScGeom / Law2_ScGeom_FrictPhys_CundallStrack):
//   n       unit normal from particle i to particle j (branch vector l = x_j - x_i, periodic shift
//           included), overlap delta = r_i + r_j - |l| > 0 in contact;
//   f       force exerted ON j BY i (so -f acts on i); its normal part is repulsive, +F_n n;
//   F_s     the incremental shear force on j, rotated with the contact as the normal turns.
#include <bit>
#include <cmath>
#include <cstdint>

namespace munsat::runtime {

// c ? a : b as a bit blend: the compiler keeps both operands evaluated (no branch it could sink
// them into), so loops over contacts stay branch-free and vectorise
inline double select(bool c, double a, double b) {
  const std::uint64_t m = std::uint64_t{0} - static_cast<std::uint64_t>(c);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & m) | (std::bit_cast<std::uint64_t>(b) & ~m));
}

// Per-pair input the sub-models see (already computed by the engine kernel).
struct PairKinematics {
  double nx, ny, nz;      // unit normal i -> j
  double delta;           // overlap (> 0 in contact, < 0 for a gap)
  double vtx, vty, vtz;   // tangential relative velocity of j's contact point w.r.t. i's
  double kn;              // normal stiffness of the pair (precomputed at list build)
};

// Linear normal spring, k_n = 2 E R1 R2 / (R1 + R2) (YADE FrictPhys with one material);
// no tensile force: called only for delta > 0.
struct LinearNormal {
  static double stiffness(double young, double ri, double rj) {
    return 2.0 * young * ri * rj / (ri + rj);
  }
  static double force(double kn, double delta) { return kn * delta; }
  static double force(const PairKinematics& k) { return force(k.kn, k.delta); }
};

// Incremental linear shear spring k_s = ratio * k_n, Coulomb cap |F_s| <= tan(phi) F_n.
struct CoulombTangential {
  double ratio = 0.25;   // k_s / k_n (YADE FrictMat "poisson" default 0.25)
  double tan_phi = 0.0;  // set per stage (compaction friction may differ)
  // Updates F_s in place; returns true if the Coulomb cap was active (sliding).
  bool update(const PairKinematics& k, double dt, double fn, double& fsx, double& fsy,
              double& fsz) const {
    return update(k.kn, k.vtx, k.vty, k.vtz, dt, fn, fsx, fsy, fsz);
  }
  // the same from scalars (no struct in the engine's SIMD loop over a block of contacts)
  bool update(double kn, double vtx, double vty, double vtz, double dt, double fn, double& fsx,
              double& fsy, double& fsz) const {
    const double ks = ratio * kn;
    fsx -= ks * vtx * dt;
    fsy -= ks * vty * dt;
    fsz -= ks * vtz * dt;
    const double maxfs = fn * tan_phi;
    const double fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
    // branch-free (the engine's pair kernel runs this over blocks of contacts in SIMD lanes):
    // sliding implies fs2 > maxfs^2 >= 0, so the scale is maxfs / |F_s|; otherwise it is 1.0,
    // and x * 1.0 == x bitwise
    // (the square root and the quotient are evaluated in every case; their value is used only
    // when sliding, fs2 > 0)
    const bool slide = fs2 > maxfs * maxfs;
    const double q = maxfs / std::sqrt(fs2);
    const double s = select(slide, q, 1.0);
    fsx *= s; fsy *= s; fsz *= s;
    return slide;
  }
};

// Capillary slot. The dry model: inactive, compiled out of the loop (if constexpr).
// A wet sub-model (issue 5) provides active = true, a range() for the neighbour search and
// force(...) returning the attractive central force magnitude for a pair that holds a bridge;
// PairState::bridge carries the per-pair state that lives as long as the bridge.
struct NoCapillary {
  static constexpr bool active = false;
  static double range() { return 0.0; }
  static double force(double /*delta*/, double /*ri*/, double /*rj*/) { return 0.0; }
};

template <class Normal, class Tangential, class Capillary>
struct ContactModel {
  using normal_type = Normal;
  using tangential_type = Tangential;
  using capillary_type = Capillary;
  Normal normal;
  Tangential tangential;
  Capillary capillary;
};

using DryLinearModel = ContactModel<LinearNormal, CoulombTangential, NoCapillary>;

}  // namespace munsat::runtime
