#pragma once
// The DEM engine: spheres in a periodic, homogeneously deforming cell. A facade over its parts,
// each taking the state explicitly: the Verlet list (runtime/neighbour_list.hpp), the force pass
// with the contact laws (runtime/force_pass.hpp, runtime/contact/), the integrator
// (runtime/integrator.hpp).
//
// State representation (documented choice):
//   * positions are stored in REDUCED (cell) coordinates s, x = H s, where H = [a1 a2 a3] holds
//     the cell's edge vectors as columns (YADE's Cell.hSize);
//   * velocities v are the FLUCTUATING velocities (YADE's velocity minus velGrad * x);
//   * the cell evolves with the velocity gradient L (YADE's Cell.velGrad): H <- (I + L dt) H;
//   * a step moves s by H_new^{-1} v dt, so x_new = (I + L dt) x + v dt: particles follow the cell
//     affinely and exactly (a pure affine deformation leaves s unchanged) plus their fluctuation.
//   The relative velocity of a pair includes the affine part L l (l the branch vector with its
//   periodic shift), as YADE's ScGeom::getIncidentVel with the cell's shiftVel.
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <string>

#include "runtime/contact/laws.hpp"
#include "runtime/dem_state.hpp"
#include "runtime/force_pass.hpp"
#include "runtime/neighbour_list.hpp"
#include "runtime/thread_governor.hpp"

namespace munsat::runtime {

struct EngineParams {
  double density = 2650.0;
  double young = 1e8;
  double stiffness_ratio = 0.25;
  double tan_phi = std::tan(30.0 * 3.14159265358979323846 / 180.0);
  double damping = 0.2;
  double dt_fraction = 0.5;
  double dt_fixed = 0.0;      // > 0 overrides the automatic step
  double skin_factor = 0.2;   // skin = skin_factor * mean radius
  double gap = 0.0;           // interaction range beyond contact (m), integrator.interaction_gap
  bool orientations = false;  // integrate the spheres' orientations (output.orientations)
  ContactChoice contact;      // the contact laws and their [material] values (young, stiffness_ratio above)
};

class Engine {
 public:
  // The spheres. Between list builds the integrator advances positions and velocities in the force
  // pass's packed copies only (runtime/integrator.hpp); particles() first writes them back into
  // Particles::s / v / w. edit_particles() is for changing the spheres: the packed copies are made
  // again from them at the next force pass.
  const Particles& particles() const { write_back(); return p_; }
  Particles& edit_particles() { write_back(); kin_.valid = false; return p_; }
  std::size_t size() const { return p_.size(); }
  Pairs pairs;
  Mat3 H = Mat3::Identity();      // cell edge vectors as columns
  Mat3 L = Mat3::Zero();          // velocity gradient
  Mat3 Href = Mat3::Identity();   // cell at the last list build
  EngineParams par;
  bool wet = false;  // a capillary law is attached (attach_capillary)
  double dt = 0.0;
  double time = 0.0;
  std::int64_t step = 0;
  std::int64_t n_rebuilds = 0;
  bool need_build = true;
  Sums sums;                 // from the last force pass with sums
  double unbalanced = 0.0;   // mean |F_i| / mean |f_c| (YADE's unbalancedForce)
  double max_disp = 0.0;     // max fluctuating displacement since the last build (+inf when one is not finite)
  bool want_sums = true;     // compute the stress / stiffness / unbalanced-force sums in the next force passes
  // a pass with sums also writes p.f / p.t (off: written by materialize_forces, before a list
  // build and for output; the trajectory is the same either way)
  bool want_particle_forces = true;
  // a pass with sums also writes each contact's force (Pairs::out: VTK frames, the Python final
  // state); off, Pairs::out keeps older values and nothing may read it
  bool want_pair_forces = true;
  double list_r_max = 0.0, list_skin = 0.0;  // r_max and skin at the last list build (checkpointed)
  double list_r_min = 0.0;  // r_min at the last list build (from the radii on restore; the health check)

  Engine() { set_params(EngineParams{}); }
  void set_params(const EngineParams& ep);  // also (re)configures the contact laws
  void set_friction_deg(double deg);
  void set_friction(double tan_phi);
  const ContactLaws& laws() const { return laws_; }
  bool rolling() const;  // the selected rolling law is active (its history is stored and checkpointed)
  // Critical time step: min(sqrt(m_min / k_n,max), sqrt(m_min / (3.5 k_t,max)), sqrt(I_min / k_r,max))
  // with each sub-model's stiffness for the largest pair (k_r only with a rolling law).
  double critical_dt() const;
  void update_dt();
  double volume() const { return std::abs(H.determinant()); }
  double r_max() const;
  double r_min() const;
  double r_mean() const;
  double skin() const { return par.skin_factor * r_mean(); }

  // Wet scenes: the capillary law (its lookup is owned by WetCoupling) and its range beyond
  // contact (m): the list is rebuilt when the range grows.
  void attach_capillary(const munsat::SceneLookup* lookup);
  void set_capillary_range(double range_m);
  double interaction_gap() const { return std::max(par.gap, capillary_range_); }

  Vec3 position(std::size_t k) const {
    const Particles& p = particles();
    return H * Vec3(p.s[0][k], p.s[1][k], p.s[2][k]);
  }
  // Forces for the current configuration (rebuilds the list if needed); fills sums if want_sums.
  void compute_forces();
  // Makes p.f / p.t the forces of the last pass (they may be kept in the force pass's loads only).
  void materialize_forces() { forces_.materialize(p_, pairs); }
  // Advances velocities, the cell (with L) and the positions by dt.
  void integrate();
  // compute_forces + integrate, with the velocity gradient unchanged.
  void advance() { compute_forces(); integrate(); }

  // full_range: list every pair within the capillary range, bridge or not (bridges formed at a
  // distance: WetCoupling::form_distant); otherwise pairs beyond contact + skin are listed only
  // while they carry a bridge.
  void build_list(bool full_range = false);
  bool list_invalid() const;
  void index_pairs();  // CSR and force-pass layout from pairs.i / pairs.j (after a build or restore)
  // The packed kinematics are made again from Particles at the next force pass (edit_particles()
  // does this too).
  void invalidate_kinematics() { write_back(); kin_.valid = false; }

  // The SIMD variant of the contact-law block this CPU runs ("AVX2", "SSE4.2" or the baseline; the
  // integrator runs its AVX2 loop with "AVX2", else its scalar one; MUNSAT_SIMD=sse2|sse4.2|avx2
  // caps it; bitwise the same results in each).
  // Throws std::runtime_error on a bad MUNSAT_SIMD.
  static const char* simd_variant();

  // The thread count of each step (runtime/thread_governor.hpp): the requested one, or one thread
  // while that is faster on a busy machine.
  const ThreadGovernor& thread_governor() const { return threads_; }

  // Measurements.
  double kinetic_energy() const;  // translational (fluctuating) + rotational (J)
  double porosity() const;
  void coordination(double& z, double& z_mech, std::int64_t& n_contacts,
                    std::int64_t& n_rattlers) const;

 private:
  ListBuild list_build(bool full_range = false) const;
  void write_back() const;  // Particles::s / v / w from the packed kinematics when those are ahead
  mutable Particles p_;
  ContactLaws laws_;
  TableCapillary capillary_;
  double capillary_range_ = 0.0;
  ForcePass forces_;
  mutable KinematicsSnapshot kin_;
  ThreadGovernor threads_;
};

}  // namespace munsat::runtime
