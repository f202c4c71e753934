#pragma once
// The state the engine's parts work on, passed to them explicitly: the spheres (Particles) and the
// Verlet list with its per-pair history and per-step outputs (Pairs).
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <vector>

#include "runtime/contact/capillary_table.hpp"

namespace munsat::runtime {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Fixed chunk counts: independent of the thread count (list build; force pass and reductions).
inline constexpr int kChunks = 128;
inline constexpr int kPartChunks = 16;

// Spheres, structure of arrays.
struct Particles {
  std::array<std::vector<double>, 3> s;  // reduced positions
  std::array<std::vector<double>, 3> v;  // fluctuating velocity (m/s)
  std::array<std::vector<double>, 3> w;  // angular velocity (rad/s)
  std::array<std::vector<double>, 3> f;  // force (N), contact sum
  std::array<std::vector<double>, 3> t;  // torque (N m)
  std::array<std::vector<double>, 4> q;  // orientation quaternion (w, x, y, z)
  std::array<std::vector<double>, 3> sref;  // reduced positions at the last list build
  std::vector<double> r, m, inv_m, inv_I;   // inv_m = inv_I = 0: a sphere held fixed
  std::vector<std::int64_t> id;  // original index (output order)
  std::size_t size() const { return r.size(); }
  void resize(std::size_t n);
  void add(const Vec3& s_, double radius, double density, std::int64_t ident);
};

// The Verlet list with per-pair persistent state (contact history) and per-step outputs.
struct Pairs {
  std::vector<std::int32_t> i, j;
  std::array<std::vector<double>, 3> shift;  // integer image shift of j, in reduced coords
  std::vector<double> kn;                    // the normal law's pair coefficient (pair_coefficient)
  // persistent state (lives as long as the contact / bridge)
  std::array<std::vector<double>, 3> fs;       // tangential law's history (shear force, or displacement)
  std::array<std::vector<double>, 3> nprev;    // previous normal
  std::array<std::vector<double>, 3> rolling;  // rolling law's history (moment on i); empty without one
  std::vector<std::uint8_t> touching;          // 1 while in contact
  std::vector<std::uint8_t> bridge;            // 1 while a capillary bridge lives
  CapillaryPairs capillary;                    // wet scenes only: the bridges (empty when dry)
  void set_bridge(std::size_t k, munsat::PairBridge b) {
    capillary.set(k, std::move(b));
    bridge[k] = 1;
  }
  void clear_bridge(std::size_t k) {  // the bridge and the force it exerted
    if (k < bpos.size() && bpos[k] >= 0) bout[static_cast<std::size_t>(bpos[k])] = BoundaryOut{};
    capillary.clear(k);
    bridge[k] = 0;
    out[k] = Out{};
  }
  void size_wet() { capillary.resize(size()); }  // new entries: no bridge
  void size_rolling() { for (auto& c : rolling) c.resize(size(), 0.0); }
  // per-pair outputs for the contact output (VTK, Python): written by a pass with sums when
  // Engine::want_pair_forces is set (otherwise left as they were), zeroed when a contact is lost
  struct alignas(32) Out {
    double fx = 0, fy = 0, fz = 0;  // total force on j (normal + shear)
    double fn = 0;                  // normal force magnitude
  };
  std::vector<Out> out;
  // per-particle CSR: entries 2*pair + (particle is j)
  std::vector<std::int32_t> off, ent;
  // force-pass layout (see ForcePass): pair offset of each fixed particle chunk, and per particle
  // the "boundary" pairs where it is j and i lies in an earlier chunk
  std::vector<std::int32_t> pchunk, boff, bent;
  // the boundary pairs' contributions to their j, stored at their CSR position (bpos[k], -1 when
  // pair k is not a boundary pair) so the gather reads them in sequence: force, and the torque
  // it subtracts ((r_j - h) (n x F_s), plus the rolling moment on i); zero while the pair exerts
  // no force (built by index_pairs)
  struct BoundaryOut { double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0; };
  std::vector<std::int32_t> bpos;
  std::vector<BoundaryOut> bout;
  // force-pass hot index (built by index_pairs, not checkpointed): first pair of each particle
  // as i (pairs are sorted by i), and j with its integer image shift packed in 8 bytes
  struct PartnerImage { std::int32_t j; std::int8_t sx, sy, sz, pad; };
  std::vector<std::int32_t> ioff;
  std::vector<PartnerImage> partner;
  std::size_t size() const { return i.size(); }
  void resize(std::size_t n);
};

}  // namespace munsat::runtime
