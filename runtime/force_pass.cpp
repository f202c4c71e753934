#include "runtime/force_pass.hpp"

namespace munsat::runtime {

void ForcePass::run(const ContactLaws& laws, const TableCapillary* capillary, bool want_sums, Particles& p,
                    Pairs& pairs, const CellMotion& cell, KinematicsSnapshot& kin, Sums& sums, double& unbalanced) {
  // orthogonal cell and diagonal velocity gradient: the kernel skips the zero products
  const Mat3& H = cell.H;
  const Mat3& L = cell.L;
  const bool diag = H(0, 1) == 0.0 && H(0, 2) == 0.0 && H(1, 0) == 0.0 && H(1, 2) == 0.0 && H(2, 0) == 0.0 &&
                    H(2, 1) == 0.0 && L(0, 1) == 0.0 && L(0, 2) == 0.0 && L(1, 0) == 0.0 && L(1, 2) == 0.0 &&
                    L(2, 0) == 0.0 && L(2, 1) == 0.0;
  if (!kin.valid) pack_kinematics(p, kin);  // after a list build, a restore or a change of the spheres
  if (capillary) run_wet(laws, *capillary, want_sums, diag, p, pairs, cell, kin, sums, unbalanced);
  else run_dry(laws, want_sums, diag, p, pairs, cell, kin, sums, unbalanced);
}

void pack_kinematics(const Particles& p, KinematicsSnapshot& kin) {
  const std::size_t n = p.size();
  kin.pos.resize(n);
  kin.vel.resize(n);
#pragma omp parallel for schedule(static) if (n > 1000)
  for (std::size_t k = 0; k < n; ++k) {
    kin.pos[k] = {p.s[0][k], p.s[1][k], p.s[2][k], p.r[k]};
    kin.vel[k] = {p.v[0][k], p.v[1][k], p.v[2][k], 0.0, p.w[0][k], p.w[1][k], p.w[2][k], 0.0};
  }
  kin.valid = true;
}

void ForcePass::materialize(Particles& p, const Pairs& pairs) {
  if (forces_at != ForcesAt::kLoadsWithoutBoundary) return;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const SphereLoad A = with_boundary_pairs(loads[i], i, pairs);
    p.f[0][i] = A.fx; p.f[1][i] = A.fy; p.f[2][i] = A.fz;
    p.t[0][i] = A.tx; p.t[1][i] = A.ty; p.t[2][i] = A.tz;
  }
  forces_at = ForcesAt::kParticles;
}

}  // namespace munsat::runtime
