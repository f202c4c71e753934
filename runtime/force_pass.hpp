#pragma once
// The force pass: contact and capillary forces of every pair of the Verlet list, summed into the
// spheres deterministically, and (on request) the stress / stiffness / unbalanced-force sums.
//
// Determinism: the spheres (sorted spatially) are cut into kPartChunks fixed index ranges, and the
// pairs (sorted by i) into the matching ranges. A chunk sums the forces of its own pairs directly
// into its spheres in pair order; a pair whose j lies in a later chunk ("boundary" pair) stores
// its force in per-pair storage instead, and every sphere then adds its boundary pairs in a fixed
// CSR order. Reductions are per chunk, summed in order. Chunks are fixed, threads take whole
// chunks: the result is bitwise independent of the thread count. Which chunks a thread takes
// (the same ones in the force pass and the integration, balanced by pair count) is
// runtime/chunk_split.hpp. The per-pair work is the contact law of runtime/contact/, a template
// argument (runtime/force_pass_kernel.hpp).
#include <cstdint>
#include <vector>

#include "runtime/contact/laws.hpp"
#include "runtime/dem_state.hpp"

namespace munsat::runtime {

// Quantities summed over contacts / particles (deterministic reductions).
struct Sums {
  Mat3 sigma = Mat3::Zero();    // contact stress (Pa), compression positive
  Mat3 sigma_n = Mat3::Zero();  // normal part
  Mat3 sigma_t = Mat3::Zero();  // shear part
  Vec3 stiff = Vec3::Zero();    // (1/V) sum k_n l_k^2 n_k^2: affine stiffness per axis (Pa), k_n = dF_n/d delta
  double sum_fc = 0.0;          // sum of contact force magnitudes
  std::int64_t n_contacts = 0;
  Mat3 sigma_cap = Mat3::Zero();  // wet: Eq. 5 (1/V) sum f_cap (x) l of the bridges (Pa, compression positive)
  std::int64_t n_bridges = 0;     // wet: bridges that exerted a force in this pass
  Mat3 total() const { return sigma + sigma_cap; }  // Eq. 2: Sigma = sigma_cont + sigma_cap
};

// The packed copy of the kinematics the pair kernel reads (one random access per partner instead
// of ten), advanced by the integrator at every step (positions and velocities live only here
// between list builds), made from Particles by the force pass or the integrator when not valid.
struct alignas(32) PackedPosition { double sx, sy, sz, r; };
struct alignas(64) PackedVelocity { double vx, vy, vz, pad0, wx, wy, wz, pad1; };
struct KinematicsSnapshot {
  std::vector<PackedPosition> pos;
  std::vector<PackedVelocity> vel;
  bool valid = false;  // false after a list build, a restore or a direct change of the state
  // the integrator advanced pos / vel and not yet Particles::s / v / w (Engine::particles() writes
  // them back)
  bool ahead = false;
};

// The packed copies made from the spheres' arrays (valid afterwards): by the force pass when they
// are not valid, and by the integrator when the spheres were changed since the pass.
void pack_kinematics(const Particles& p, KinematicsSnapshot& kin);

// A sphere's force and torque total, one cache line.
struct alignas(64) SphereLoad { double fx, fy, fz, tx, ty, tz, pad0, pad1; };

// Sphere i's load with its boundary pairs' contributions added, in their CSR order.
inline SphereLoad with_boundary_pairs(SphereLoad A, std::size_t i, const Pairs& pairs) {
  for (std::int32_t e = pairs.boff[i]; e < pairs.boff[i + 1]; ++e) {
    const Pairs::BoundaryOut& o = pairs.bout[static_cast<std::size_t>(e)];
    A.fx += o.fx; A.fy += o.fy; A.fz += o.fz;
    A.tx -= o.tx; A.ty -= o.ty; A.tz -= o.tz;
  }
  return A;
}

// Where the last force pass left the per-sphere totals.
enum class ForcesAt {
  kParticles,            // in Particles::f / t
  kParticlesAndLoads,    // there and in ForcePass::loads (a pass with sums and particle_forces on)
  kLoadsWithoutBoundary  // only in loads, without the boundary pairs (every other pass: the
                         // integrator adds them while it reads the forces)
};

// The cell as the force pass sees it.
struct CellMotion {
  Mat3 H;     // edge vectors as columns
  Mat3 L;     // velocity gradient
  double dt;  // time step (s)
};

class ForcePass {
 public:
  std::vector<SphereLoad> loads;
  ForcesAt forces_at = ForcesAt::kParticles;
  // A pass with sums also writes Particles::f / t (and the complete loads); without, they are
  // written when needed (materialize). Either way the integrator reads the same totals.
  bool particle_forces = true;
  // A pass with sums also writes each contact's force to Pairs::out (off: not written at all).
  bool pair_forces = true;

  // Forces of every pair with the selected laws; `capillary` null for a dry scene. Fills sums
  // and unbalanced when want_sums. Errors inside the parallel region (a capillary lookup that
  // fails) are collected and rethrown after it, the first in chunk order.
  void run(const ContactLaws& laws, const TableCapillary* capillary, bool want_sums, Particles& p, Pairs& pairs,
           const CellMotion& cell, KinematicsSnapshot& kin, Sums& sums, double& unbalanced);
  // Makes Particles::f / t current (before a list build permutes the spheres, or for output).
  void materialize(Particles& p, const Pairs& pairs);

  // the kernel of one contact model (runtime/force_pass_kernel.hpp)
  template <class Model, bool Stress, bool Diag>
  void kernel(const Model& model, Particles& p, Pairs& pairs, const CellMotion& cell, KinematicsSnapshot& kin,
              Sums& sums, double& unbalanced);

  // one translation unit each (compile time): every dry / every wet model of the laws
  void run_dry(const ContactLaws& laws, bool want_sums, bool diag, Particles& p, Pairs& pairs, const CellMotion& cell,
               KinematicsSnapshot& kin, Sums& sums, double& unbalanced);
  void run_wet(const ContactLaws& laws, const TableCapillary& capillary, bool want_sums, bool diag, Particles& p,
               Pairs& pairs, const CellMotion& cell, KinematicsSnapshot& kin, Sums& sums, double& unbalanced);
};

}  // namespace munsat::runtime
