#pragma once
// Wet coupling: the capillary table of a wet scene, the bridges' life cycle outside the
// hot loop (u_c changes, createDistantMeniscii-style formation, resume) and the muUNSAT stress
// measurements of Eqs. 2-5 and 10, summed on output steps only.
//
// Sign convention: compression positive, as sigma_cont in runtime/force_pass.hpp, i.e.
// sigma = (1/V) sum f (x) l with f the force ON j BY i and l = x_j - x_i. A bridge pulls j towards
// i, f_cap = -F n, so its Eq. 5 term -(F |l| / V) n (x) n is negative (tensile): the mean of
// sigma_cap is negative, as Bishop's -u_c S_r delta is for a suction u_c > 0. Eq. 4 is
// -(1/V) sum [u_c (mu_Vw + mu_Ssw) + gamma (mu_Saw + mu_Gamma)] with each tensor
// a e(x)e + b (delta - e(x)e) about the bridge axis e = n, scaled by R2^3 (mu_Vw, mu_Ssw) or
// R2^2 (mu_Saw, mu_Gamma); the per-bridge identity
//   u* (mu_Vw + mu_Ssw) + (mu_Saw + mu_Gamma) = [2 pi F* (1/r + 1 + d*), 0]
// makes it -(1/V) sum F (R1 + R2 + D) e (x) e: the same sign and value as Eq. 5 when the branch
// length is the bridge's R1 + R2 + D. While two spheres overlap the bridge is evaluated at
// contact (D = 0) but |l| < R1 + R2: Eq. 5 with the real branch vector (sigma_cap, the one in
// Sigma, the stress the particles' equilibrium sees) differs from the bridge's own Eq. 5
// (sigma_cap_eq5_bridge, |l| -> R1 + R2 + max(D, 0)) by the overlaps; the Eq. 4 check compares
// the tabulated tensors with the latter. Both are written.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "common/table_lookup.hpp"
#include "runtime/engine.hpp"

namespace munsat::runtime {

struct WetMeasure {
  double u_c = 0.0;
  std::int64_t n_bridges = 0;
  double water_volume = 0.0;  // m3, sum of bridge volumes
  double void_volume = 0.0;   // m3, V - sum 4/3 pi R^3
  double S_r = 0.0;           // water_volume / void_volume
  double water_content = 0.0; // gravimetric: rho_w V_w / (rho_s V_s), rho_w = 1000 kg/m3
  Mat3 sigma_cap = Mat3::Zero();          // Eq. 5, (1/V) sum f_cap (x) l, real branch vectors
  Mat3 sigma_cap_bridge = Mat3::Zero();   // Eq. 5 with |l| = R1 + R2 + max(D, 0) (the bridge's length)
  Mat3 sigma_cap_eq4 = Mat3::Zero();      // Eq. 4 from the tabulated tensors
  Mat3 sigma_cap_eq4_closed = Mat3::Zero();  // Eq. 4 with mu_Ssw, mu_Gamma in closed form from delta1, delta2, theta
  // contributions to Eq. 4 (Pa): -u_c mu_Vw / V, -u_c mu_Ssw / V, -gamma mu_Saw / V, -gamma mu_Gamma / V
  Mat3 c_Vw = Mat3::Zero(), c_Ssw = Mat3::Zero(), c_Saw = Mat3::Zero(), c_Gamma = Mat3::Zero();
  double rel_eq4_eq5 = 0.0;         // ||eq4 - eq5_bridge||_F / ||eq5_bridge||_F
  double rel_eq4c_eq5 = 0.0;        // same with the closed-form mu_Ssw, mu_Gamma
  double rel_overlap = 0.0;         // ||eq5 - eq5_bridge||_F / ||eq5||_F (overlap effect)
  bool check_flag = false;          // rel_eq4_eq5 > check_tolerance
  Mat3 sigma_total = Mat3::Zero();  // Eq. 2: sigma_cont + sigma_cap
  Mat3 bishop = Mat3::Zero();       // Eq. 10: -u_c S_r delta
};

class WetCoupling {
 public:
  // Number of SceneLookup constructions in this process (a dry scene must load no table: tested).
  static std::atomic<int>& lookups_loaded();
  // The Eq. 4 / Eq. 5 check flags a relative difference above this: the default table's spec
  // bound on the interpolated V* (1e-3, tables/water_glass.toml; F* is within 1e-4), which bounds
  // the interpolation error of each tabulated tensor relative to F* |l*|.
  static constexpr double check_tolerance = 1e-3;

  // Loads the table slice for theta, the radius range and u_c. Errors are InputErrors naming the
  // scene key (material.table, material.contact_angle, particles radii, stage.N.u_c).
  WetCoupling(const std::string& table, double surface_tension, double contact_angle_deg, double radius_min,
              double radius_max, double u_c, const std::string& uc_key);

  // Attaches to the engine (wet kernel, neighbour range) at the current u_c.
  void attach(Engine& eng);
  // New capillary pressure: the slice is rebuilt, every living bridge gets its new PairBridge,
  // those at a gap >= their new rupture distance break; none form at a distance. Neighbour range updated.
  void set_capillary_pressure(Engine& eng, double u_c, const std::string& uc_key);
  // Checks that the table covers u_c (an InputError naming uc_key if not); the capillary pressure
  // in force stays as it is.
  void check_capillary_pressure(double u_c, const std::string& uc_key);
  // Forms a bridge at every pair closer than its rupture distance (YADE's createDistantMeniscii).
  std::int64_t form_distant(Engine& eng);
  // After a checkpoint restore: PairBridge of every flagged pair from the lookup.
  void restore_bridges(Engine& eng);
  // Largest rupture distance (m) any pair of the scene can have, from the slice's nodes.
  double max_rupture_gap_m() const { return max_rupture_m_; }
  double capillary_pressure() const { return lookup_->scene().capillary_pressure; }
  const SceneLookup& lookup() const { return *lookup_; }

  // Measurements (output steps only).
  WetMeasure measure(const Engine& eng) const;

 private:
  void update_range(Engine& eng);
  std::unique_ptr<SceneLookup> lookup_;
  std::string table_;
  double max_rupture_m_ = 0.0;
};

// Branch vector l (from i to j, periodic shift included) of pair k.
Vec3 branch_vector(const Engine& eng, std::size_t k);

}  // namespace munsat::runtime
