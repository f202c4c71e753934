#pragma once
// The dry DEM core: spheres in a periodic, homogeneously deforming cell.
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
//
// Time integration: leapfrog (YADE NewtonIntegrator) with Cundall's non-viscous local damping
// per component, F_d = F (1 - damping sign(F . v_mid)), on translations and rotations.
//
// Neighbours: a Verlet list of pairs within r_i + r_j + gap + skin, built with cell lists in
// reduced coordinates (bin widths from the cell's face distances, so sheared cells are handled),
// rebuilt when 2 max|fluct. displacement| + ||H H_ref^{-1} - I||_F (2 r_max + gap + skin) > skin,
// which bounds every pair's change of distance since the build (the list stays exact).
// Particles are spatially sorted (by bin) at every rebuild; contact history is carried over.
//
// Determinism: the spheres (sorted spatially) are cut into kPartChunks fixed index ranges, and the
// pairs (sorted by i) into the matching ranges. A chunk sums the forces of its own pairs directly
// into its spheres in pair order; a pair whose j lies in a later chunk ("boundary" pair) stores
// its force in per-pair storage instead, and every sphere then adds its boundary pairs in a fixed
// CSR order. Reductions are per chunk, summed in order. Chunks are fixed, threads take whole
// chunks: the result is bitwise independent of the thread count. Which chunks a thread takes
// (the same ones in the force pass and the integration, balanced by pair count) is
// runtime/chunk_split.hpp.
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/capillary_model.hpp"
#include "runtime/chunk_split.hpp"
#include "runtime/models.hpp"

namespace munsat::runtime {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Fixed chunk counts: independent of the thread count (list build; force pass and reductions).
inline constexpr int kChunks = 128;
inline constexpr int kPartChunks = 16;

struct Particles {
  std::array<std::vector<double>, 3> s;  // reduced positions
  std::array<std::vector<double>, 3> v;  // fluctuating velocity (m/s)
  std::array<std::vector<double>, 3> w;  // angular velocity (rad/s)
  std::array<std::vector<double>, 3> f;  // force (N), contact sum
  std::array<std::vector<double>, 3> t;  // torque (N m)
  std::array<std::vector<double>, 4> q;  // orientation quaternion (w, x, y, z)
  std::array<std::vector<double>, 3> sref;  // reduced positions at the last list build
  std::vector<double> r, m, inv_m, inv_I;
  std::vector<std::int64_t> id;  // original index (output order)
  std::size_t size() const { return r.size(); }
  void resize(std::size_t n);
  void add(const Vec3& s_, double radius, double density, std::int64_t ident);
};

// The Verlet list with per-pair persistent state (contact history) and per-step outputs.
struct Pairs {
  std::vector<std::int32_t> i, j;
  std::array<std::vector<double>, 3> shift;  // integer image shift of j, in reduced coords
  std::vector<double> kn;                    // normal stiffness
  // persistent state (lives as long as the contact / bridge)
  std::array<std::vector<double>, 3> fs;     // shear force on j
  std::array<std::vector<double>, 3> nprev;  // previous normal
  std::vector<std::uint8_t> touching;        // 1 while in contact
  std::vector<std::uint8_t> bridge;          // capillary slot (issue 5): 1 while a bridge lives
  std::vector<munsat::PairBridge> pb;        // wet scenes only (Engine::wet): the bridge of pair k
  std::vector<double> fcap0;                // wet: its force at contact (N), 0 without a bridge (hot-loop cache)
  std::vector<BridgeHot> hot;               // wet: its hot scalars for the force at a gap (kernel)
  // (re)sets the bridge of pair k (wet scenes): pb, fcap0, hot together
  void set_bridge(std::size_t k, munsat::PairBridge b, double surface_tension) {
    pb[k] = std::move(b);
    fcap0[k] = pb[k].force_newton(0.0);
    hot[k] = BridgeHot::of(pb[k], surface_tension);
    bridge[k] = 1;
  }
  void clear_bridge(std::size_t k) {
    if (k < bpos.size() && bpos[k] >= 0) bout[static_cast<std::size_t>(bpos[k])] = BOut{};
    pb[k] = munsat::PairBridge{};
    fcap0[k] = 0.0;
    hot[k] = BridgeHot{};
    bridge[k] = 0;
  }
  void size_wet() {  // pb, fcap0, hot to the list size (new entries: no bridge)
    pb.resize(size()); fcap0.resize(size(), 0.0); hot.resize(size());
  }
  // per-step outputs, one cache line per pair for the gather (zero for pairs not in contact)
  struct alignas(64) Out {
    double fx = 0, fy = 0, fz = 0;  // total force on j (normal + shear)
    double cx = 0, cy = 0, cz = 0;  // n x F_s (torques: -(r - h) c on both spheres)
    double h = 0;                   // half overlap
    double fn = 0;                  // normal force magnitude
  };
  std::vector<Out> out;
  // per-particle CSR: entries 2*pair + (particle is j)
  std::vector<std::int32_t> off, ent;
  // force-pass layout (see Engine::force_kernel): pair offset of each fixed particle chunk, and
  // per particle the "boundary" pairs where it is j and i lies in an earlier chunk
  std::vector<std::int32_t> pchunk, boff, bent;
  // the boundary pairs' contributions to their j, stored at their CSR position (bpos[k], -1 when
  // pair k is not a boundary pair) so the gather reads them in sequence: force and the torque
  // product (r_j - h) (n x F_s); zero while the pair exerts no force (built by index_pairs)
  struct BOut { double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0; };
  std::vector<std::int32_t> bpos;
  std::vector<BOut> bout;
  // force-pass hot index (built by index_pairs, not checkpointed): first pair of each particle
  // as i (pairs are sorted by i), and j with its integer image shift packed in 8 bytes
  struct JS { std::int32_t j; std::int8_t sx, sy, sz, pad; };
  std::vector<std::int32_t> ioff;
  std::vector<JS> js;
  std::size_t size() const { return i.size(); }
  void resize(std::size_t n);
};

struct EngineParams {
  double density = 2650.0;
  double young = 1e8;
  double stiffness_ratio = 0.25;
  double tan_phi = std::tan(30.0 * 3.14159265358979323846 / 180.0);
  double damping = 0.2;
  double dt_fraction = 0.5;
  double dt_fixed = 0.0;      // > 0 overrides the automatic step
  double skin_factor = 0.2;   // skin = skin_factor * mean radius
  double gap = 0.0;           // interaction range beyond contact (m), for capillary bridges
};

// Quantities summed over contacts / particles (deterministic reductions).
struct Sums {
  Mat3 sigma = Mat3::Zero();    // contact stress (Pa), compression positive
  Mat3 sigma_n = Mat3::Zero();  // normal part
  Mat3 sigma_t = Mat3::Zero();  // shear part
  Vec3 stiff = Vec3::Zero();    // (1/V) sum kn l_k^2 n_k^2: affine stiffness per axis (Pa)
  double sum_fc = 0.0;          // sum of contact force magnitudes
  std::int64_t n_contacts = 0;
  Mat3 sigma_cap = Mat3::Zero();  // wet: Eq. 5 (1/V) sum f_cap (x) l of the bridges (Pa, compression positive)
  std::int64_t n_bridges = 0;     // wet: bridges that exerted a force in this pass
  Mat3 total() const { return sigma + sigma_cap; }  // Eq. 2: Sigma = sigma_cont + sigma_cap
};

class Engine {
 public:
  Particles p;
  Pairs pairs;
  Mat3 H = Mat3::Identity();      // cell edge vectors as columns
  Mat3 L = Mat3::Zero();          // velocity gradient
  Mat3 Href = Mat3::Identity();   // cell at the last list build
  EngineParams par;
  DryLinearModel model;
  // wet scenes (issue 5, runtime/wet_coupling.hpp): the kernel runs with WetLinearModel, whose
  // normal / tangential parts are copied from `model` at every force pass
  bool wet = false;
  WetLinearModel wet_model;
  double dt = 0.0;
  double time = 0.0;
  std::int64_t step = 0;
  std::int64_t n_rebuilds = 0;
  bool need_build = true;
  Sums sums;                 // from the last force pass
  double unbalanced = 0.0;   // mean |F_i| / mean |f_c| (YADE's unbalancedForce)
  double max_disp = 0.0;     // max fluctuating displacement since the last build (+inf when one is not finite)

  void set_params(const EngineParams& ep);
  void set_friction_deg(double deg);
  double critical_dt() const;  // min(sqrt(m_min/kn_max), sqrt(m_min/(3.5 ks_max)))
  void update_dt();
  double volume() const { return std::abs(H.determinant()); }
  double r_max() const;
  double r_mean() const;
  double skin() const { return par.skin_factor * r_mean(); }

  Vec3 position(std::size_t k) const {
    return H * Vec3(p.s[0][k], p.s[1][k], p.s[2][k]);
  }
  // Forces for the current configuration (rebuilds the list if needed); fills sums.
  void compute_forces();
  // Advances velocities, the cell (with L) and the positions by dt.
  void integrate();
  // compute_forces + integrate, with the velocity gradient unchanged.
  void advance() { compute_forces(); integrate(); }

  void build_list();
  bool list_invalid() const;
  void index_pairs();  // CSR and force-pass layout from pairs.i / pairs.j (after a build or restore)
  // integrate() refreshes the packed kinematics snapshot of the force pass; code that changes
  // p.s / p.v / p.w / p.r directly after an integrate() must call this before compute_forces().
  void invalidate_kinematics() { kin_valid_ = false; }
  // Request the stress / stiffness / unbalanced-force sums in the next force passes.
  bool want_sums_ = true;
  double rmax_cache_ = 0.0, skin_cache_ = 0.0;  // set at list build (part of the checkpoint)

  // The SIMD variant of the contact-law block and the integrator this CPU runs ("AVX2", "SSE4.2"
  // or the baseline; MUNSAT_SIMD=sse2|sse4.2|avx2 caps it; bitwise the same results in each).
  // Throws std::runtime_error on a bad MUNSAT_SIMD.
  static const char* simd_variant();

  // Measurements.
  double kinetic_energy() const;  // translational (fluctuating) + rotational (J)
  double porosity() const;
  void coordination(double& z, double& z_mech, std::int64_t& n_contacts,
                    std::int64_t& n_rattlers) const;

 private:
  template <class Model, bool Stress, bool Diag>
  void force_kernel(const Model& model);
  struct alignas(64) FT { double fx, fy, fz, tx, ty, tz, p0, p1; };
  std::vector<FT> ft_;
  std::vector<std::array<double, 16>> chunk_;  // per-chunk reduction scratch
  // Packed kinematics snapshot for the pair kernel (refreshed every force pass from the SoA
  // state): one random access per partner instead of ten.
  struct alignas(32) KPos { double sx, sy, sz, r; };
  struct alignas(64) KVel { double vx, vy, vz, p0, wx, wy, wz, p1; };
  std::vector<KPos> kpos_;
  std::vector<KVel> kvel_;
  bool kin_valid_ = false;
  // where the last force pass left the per-sphere totals: 0 in p.f / p.t (and, 2, also in ft_),
  // 1 only in ft_ without the boundary pairs (a pass without sums: integrate() adds them while
  // it reads the forces, so p.f / p.t are not written); materialize_forces() makes p.f / p.t
  // current (before a list build permutes the spheres)
  int ft_state_ = 0;
  void materialize_forces();
  // pairs per fixed chunk, the weights of split_chunks (runtime/chunk_split.hpp)
  std::array<std::int64_t, kPartChunks> chunk_weights() const;
};

}  // namespace munsat::runtime
