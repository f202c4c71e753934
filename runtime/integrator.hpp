#pragma once
// Time integration: leapfrog (YADE NewtonIntegrator) with Cundall's non-viscous local damping per
// component, F_d = F (1 - damping sign(F . v_mid)), on translations and rotations; the cell moves
// with the velocity gradient, H <- (I + L dt) H, and a sphere by s <- s + H_new^{-1} v dt, so
// x_new = (I + L dt) x + v dt (a pure affine deformation leaves s unchanged). Orientations are
// integrated as quaternions only when asked for (output.orientations: nothing in the dynamics of
// spheres reads them; without it they keep their last value, the identity from the start).
#include "runtime/dem_state.hpp"
#include "runtime/force_pass.hpp"

namespace munsat::runtime {

struct Integrator {
  // One step with the forces the last force pass left (ForcePass::forces_at tells where), the same
  // chunks per thread as the force pass. Advances positions and velocities in the packed
  // kinematics only (made from p first when not valid) and marks them ahead of p.s / p.v / p.w
  // (Engine::particles() writes them back); orientations, with `orientations`, in p.q.
  // Returns the largest fluctuating displacement since the last list build (m).
  static double step(Particles& p, const Pairs& pairs, const ForcePass& forces, Mat3& H, const Mat3& L, double dt,
                     double damping, bool orientations, KinematicsSnapshot& kin);
};

}  // namespace munsat::runtime
