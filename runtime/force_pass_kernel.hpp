#pragma once
// The force pass's kernel, a template over the contact model (runtime/contact/contact_model.hpp),
// instantiated in force_pass_dry.cpp and force_pass_wet.cpp for every law of laws.hpp.
//
// Touching pairs in blocks: the pair pass classifies each pair (touching or not) in scalar code
// and appends the touching ones (and, wet, the bridges at a gap) to a small structure-of-arrays
// block; the contact law then runs over the whole block as one branch-free loop (SIMD lanes), and
// a last scalar loop adds the forces to the spheres in pair order. Every pair sees the same
// operations in the same order in every SIMD variant (no FMA contraction), so the result is
// bitwise the same whichever variant runs (AVX2, SSE4.2 or the baseline: simd_level).
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>

#include "runtime/chunk_split.hpp"
#include "runtime/force_pass.hpp"
#include "runtime/neighbour_list.hpp"
#include "runtime/simd_level.hpp"

namespace munsat::runtime {
namespace force_pass_detail {

constexpr int kBlock = 64;
// Software prefetch distance, in pairs, for each pair's partner sphere. Once the sphere arrays
// outgrow the caches (10^5 spheres and more) the partners' lines come from memory; requested this
// far ahead they arrive in time (ns per contact-step at 1.25e6 spheres: bench/results/scaling.md).
constexpr std::size_t kPartnerAhead = 32;
struct alignas(64) Block {
  // inputs (gathered by the pair pass)
  alignas(64) double lx[kBlock], ly[kBlock], lz[kBlock], d2[kBlock], rs[kBlock];
  alignas(64) double dvx[kBlock], dvy[kBlock], dvz[kBlock];   // v_j - v_i
  alignas(64) double swx[kBlock], swy[kBlock], swz[kBlock];   // w_i + w_j
  alignas(64) double ox[kBlock], oy[kBlock], oz[kBlock];      // r_i w_i + r_j w_j
  alignas(64) double kn[kBlock], fcap[kBlock];                // normal coefficient; capillary force at contact
  alignas(64) double Fx[kBlock], Fy[kBlock], Fz[kBlock];      // tangential history in (0 if new), out
  alignas(64) double npx[kBlock], npy[kBlock], npz[kBlock];   // previous normal in, normal out
  // outputs
  alignas(64) double fn[kBlock], fx[kBlock], fy[kBlock], fz[kBlock];
  alignas(64) double cx[kBlock], cy[kBlock], cz[kBlock], h[kBlock];  // n x F_s; half overlap
  alignas(64) double gx[kBlock], gy[kBlock], gz[kBlock];      // wet: force on j of a bridge at a gap
  // rolling law: w_i - w_j in, the moment on i (history) in and out
  alignas(64) double dwx[kBlock], dwy[kBlock], dwz[kBlock];
  alignas(64) double Mx[kBlock], My[kBlock], Mz[kBlock];
  // the shear force on j, for a tangential law whose history is not that force
  alignas(64) double sx[kBlock], sy[kBlock], sz[kBlock];
  // per slot: pair, i, j; kind 0 contact, 1 bridge at a gap (wet), 2 bridge ruptured in this pass
  alignas(64) double ri[kBlock], rj[kBlock];
  std::int32_t k[kBlock], i[kBlock], j[kBlock];
  std::uint8_t kind[kBlock], was[kBlock];  // was: in contact in the previous pass
};
struct BlockConsts {
  double dt;
  double l00, l01, l02, l10, l11, l12, l20, l21, l22;
};

// A history vector turned with the contact: x -= x cross (n_prev cross n), then the twist
// x -= x cross (ang n) with ang = dt/2 n.(w_i + w_j) (YADE ScGeom; +0 stays +0)
inline __attribute__((always_inline)) void turn_with_contact(double px, double py, double pz, double nx, double ny,
                                                             double nz, double ang, double& x, double& y, double& z) {
  const double ax = py * nz - pz * ny, ay = pz * nx - px * nz, az = px * ny - py * nx;
  double gx = y * az - z * ay, gy = z * ax - x * az, gz = x * ay - y * ax;
  x -= gx; y -= gy; z -= gz;
  const double tx = ang * nx, ty = ang * ny, tz = ang * nz;
  gx = y * tz - z * ty; gy = z * tx - x * tz; gz = x * ty - y * tx;
  x -= gx; y -= gy; z -= gz;
}

// The contact law over the block's cnt slots (contacts; the slots of bridges at a gap are computed
// too and ignored).
template <class Model, bool Diag>
inline __attribute__((always_inline)) void block_body(Block& b, int cnt, const BlockConsts& c, const Model& model) {
  using Normal = typename Model::normal_type;
  const double dtl = c.dt;
  // the laws and constants as locals (they cannot alias the block's arrays)
  const typename Model::tangential_type tangential = model.tangential;
  const typename Model::rolling_type rolling = model.rolling;
  const double l00 = c.l00, l01 = c.l01, l02 = c.l02, l10 = c.l10, l11 = c.l11, l12 = c.l12, l20 = c.l20,
               l21 = c.l21, l22 = c.l22;
#pragma omp simd
  for (int m = 0; m < cnt; ++m) {
    const double lx = b.lx[m], ly = b.ly[m], lz = b.lz[m], rs = b.rs[m];
    const double d = std::sqrt(b.d2[m]), inv = 1.0 / d;
    const double nx = lx * inv, ny = ly * inv, nz = lz * inv;
    const double px = b.npx[m], py = b.npy[m], pz = b.npz[m];
    const double ang = 0.5 * dtl * (nx * b.swx[m] + ny * b.swy[m] + nz * b.swz[m]);
    double Hx = b.Fx[m], Hy = b.Fy[m], Hz = b.Fz[m];
    turn_with_contact(px, py, pz, nx, ny, nz, ang, Hx, Hy, Hz);
    b.npx[m] = nx; b.npy[m] = ny; b.npz[m] = nz;
    // relative velocity of j's contact point w.r.t. i's: v_j - v_i + L l - (r_i w_i + r_j w_j) x n
    const double ox = b.ox[m], oy = b.oy[m], oz = b.oz[m];
    const double Llx = Diag ? b.dvx[m] + l00 * lx : b.dvx[m] + l00 * lx + l01 * ly + l02 * lz;
    const double Lly = Diag ? b.dvy[m] + l11 * ly : b.dvy[m] + l10 * lx + l11 * ly + l12 * lz;
    const double Llz = Diag ? b.dvz[m] + l22 * lz : b.dvz[m] + l20 * lx + l21 * ly + l22 * lz;
    const double vrx = Llx - (oy * nz - oz * ny);
    const double vry = Lly - (oz * nx - ox * nz);
    const double vrz = Llz - (ox * ny - oy * nx);
    const double vn = vrx * nx + vry * ny + vrz * nz;
    const double coef = b.kn[m], delta = rs - d;
    const double fnm = Normal::force(coef, delta);
    const double kn = Normal::stiffness(coef, delta);
    double Sx, Sy, Sz;
    tangential.update(kn, vrx - vn * nx, vry - vn * ny, vrz - vn * nz, dtl, fnm, Hx, Hy, Hz, Sx, Sy, Sz);
    b.Fx[m] = Hx; b.Fy[m] = Hy; b.Fz[m] = Hz;
    if constexpr (!Model::tangential_type::history_is_force) { b.sx[m] = Sx; b.sy[m] = Sy; b.sz[m] = Sz; }
    const double fcap = b.fcap[m];  // 0 when dry (x - 0.0 == x)
    b.fn[m] = fnm;
    b.fx[m] = (fnm - fcap) * nx + Sx; b.fy[m] = (fnm - fcap) * ny + Sy; b.fz[m] = (fnm - fcap) * nz + Sz;
    b.cx[m] = ny * Sz - nz * Sy; b.cy[m] = nz * Sx - nx * Sz; b.cz[m] = nx * Sy - ny * Sx;
    b.h[m] = 0.5 * delta;
    if constexpr (Model::rolling_type::active) {
      double Mx = b.Mx[m], My = b.My[m], Mz = b.Mz[m];
      turn_with_contact(px, py, pz, nx, ny, nz, ang, Mx, My, Mz);
      const double ri = b.ri[m], rj = b.rj[m];
      rolling.update(kn, ri * rj / (ri + rj), b.dwx[m], b.dwy[m], b.dwz[m], nx, ny, nz, dtl, fnm, Mx, My, Mz);
      b.Mx[m] = Mx; b.My[m] = My; b.Mz[m] = Mz;
    }
  }
}

// Three variants of the same source, chosen at run time (simd_level): the x86-64 baseline (SSE2),
// SSE4.2 (x86-64-v2: GCC vectorises the bit-blend select() only with SSE4.2's 64-bit compare, so
// the SSE2 variant runs the block as a scalar loop) and AVX2. None has FMA.
template <class Model, bool Diag>
void block_default(Block& b, int cnt, const BlockConsts& c, const Model& m) {
  block_body<Model, Diag>(b, cnt, c, m);
}
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
template <class Model, bool Diag>
__attribute__((target("sse4.2,popcnt"))) void block_sse42(Block& b, int cnt, const BlockConsts& c, const Model& m) {
  block_body<Model, Diag>(b, cnt, c, m);
}
template <class Model, bool Diag>
__attribute__((target("avx2"))) void block_avx2(Block& b, int cnt, const BlockConsts& c, const Model& m) {
  block_body<Model, Diag>(b, cnt, c, m);
}
#else
template <class Model, bool Diag>
void block_sse42(Block& b, int cnt, const BlockConsts& c, const Model& m) { block_body<Model, Diag>(b, cnt, c, m); }
template <class Model, bool Diag>
void block_avx2(Block& b, int cnt, const BlockConsts& c, const Model& m) { block_body<Model, Diag>(b, cnt, c, m); }
#endif

// Per-chunk sums (summed over the chunks in order after the pass).
struct ChunkSums {
  double sigma_n[9] = {}, stiff[3] = {}, sigma_t[9] = {};
  double sum_fc = 0.0, n_contacts = 0.0;
  double sigma_cap[9] = {};
  double n_bridges = 0.0;
};

// What the pair pass and the flush of one chunk share.
struct ChunkWork {
  std::size_t jend = 0;  // end of the chunk's spheres: a pair with j >= jend is a boundary pair
  int cnt = 0;       // slots of the block in use
  ChunkSums sums;
};

}  // namespace force_pass_detail

// The block's pairs: gather their kinematics and history, the contact law, bridges at a gap,
// and the forces into the spheres (own chunk) or the boundary storage.
template <class Model, bool Stress>
struct BlockFlush {
  using Block = force_pass_detail::Block;
  static constexpr bool kWet = Model::capillary_type::active;
  static constexpr bool kRolling = Model::rolling_type::active;
  const Model& model;
  Pairs& pairs;
  const PackedVelocity* __restrict vel;
  SphereLoad* __restrict loads;
  int simd;
  bool write_out;  // Pairs::out (ForcePass::pair_forces)

  // Not inlined into the pair pass: inlined, the pass's loop ran out of registers and kept its
  // counters and the cell matrix on the stack (4 % more instructions in the wet force pass).
  template <bool Diag>
  __attribute__((noinline)) void operator()(Block& blk, force_pass_detail::ChunkWork& w,
                                            const force_pass_detail::BlockConsts& bc) const {
    const int cnt = w.cnt;
    // wet: the slots of the bridges at a gap, listed without a data-dependent branch (about one
    // kept slot in ten, at random: a test per slot was a mispredicted branch)
    [[maybe_unused]] std::uint8_t gap_slot[force_pass_detail::kBlock];
    [[maybe_unused]] int n_gap_slots = 0;
    if constexpr (kWet) {
      for (int m = 0; m < cnt; ++m) {
        gap_slot[n_gap_slots] = static_cast<std::uint8_t>(m);
        n_gap_slots += static_cast<int>(blk.kind[m] != 0);
      }
      for (int q = 0; q < n_gap_slots; ++q) {  // their curve segment
        const BridgeHot& hk = pairs.capillary.hot[static_cast<std::size_t>(blk.k[gap_slot[q]])];
        __builtin_prefetch(hk.seg + hk.hint);
      }
    }
    gather(blk, cnt);
    if (simd == 2) force_pass_detail::block_avx2<Model, Diag>(blk, cnt, bc, model);
    else if (simd == 1) force_pass_detail::block_sse42<Model, Diag>(blk, cnt, bc, model);
    else force_pass_detail::block_default<Model, Diag>(blk, cnt, bc, model);
    if constexpr (kWet) bridges_at_gap(blk, gap_slot, n_gap_slots);
    scatter(blk, w);
    w.cnt = 0;
  }

  // the kinematics and history of the kept pairs
  void gather(Block& blk, int cnt) const {
    const double* __restrict fsx = pairs.fs[0].data(); const double* __restrict fsy = pairs.fs[1].data();
    const double* __restrict fsz = pairs.fs[2].data();
    const double* __restrict kn = pairs.kn.data();
    const double* __restrict npx = pairs.nprev[0].data(); const double* __restrict npy = pairs.nprev[1].data();
    const double* __restrict npz = pairs.nprev[2].data();
    [[maybe_unused]] const double* __restrict fcap = pairs.capillary.force_at_contact.data();
    const PackedVelocity* __restrict V = vel;
    for (int m = 0; m < cnt; ++m) {
      const std::size_t k = static_cast<std::size_t>(blk.k[m]);
      const PackedVelocity& Vi = V[blk.i[m]];
      const PackedVelocity& Vj = V[blk.j[m]];
      const double ri = blk.ri[m], rj = blk.rj[m];
      blk.dvx[m] = Vj.vx - Vi.vx; blk.dvy[m] = Vj.vy - Vi.vy; blk.dvz[m] = Vj.vz - Vi.vz;
      blk.swx[m] = Vi.wx + Vj.wx; blk.swy[m] = Vi.wy + Vj.wy; blk.swz[m] = Vi.wz + Vj.wz;
      blk.ox[m] = ri * Vi.wx + rj * Vj.wx; blk.oy[m] = ri * Vi.wy + rj * Vj.wy; blk.oz[m] = ri * Vi.wz + rj * Vj.wz;
      blk.kn[m] = kn[k];
      // tangential history; a new contact has none (the rotation of +0 is +0)
      const bool was = blk.was[m] != 0;
      blk.Fx[m] = select(was, fsx[k], 0.0); blk.Fy[m] = select(was, fsy[k], 0.0); blk.Fz[m] = select(was, fsz[k], 0.0);
      blk.npx[m] = npx[k]; blk.npy[m] = npy[k]; blk.npz[m] = npz[k];
      if constexpr (kWet) blk.fcap[m] = fcap[k];
      else blk.fcap[m] = 0.0;
      if constexpr (kRolling) {
        blk.dwx[m] = Vi.wx - Vj.wx; blk.dwy[m] = Vi.wy - Vj.wy; blk.dwz[m] = Vi.wz - Vj.wz;
        blk.Mx[m] = select(was, pairs.rolling[0][k], 0.0); blk.My[m] = select(was, pairs.rolling[1][k], 0.0);
        blk.Mz[m] = select(was, pairs.rolling[2][k], 0.0);
      }
    }
  }

  // bridges at a gap: the central attractive force until the gap reaches d_rupt (kind 2: ruptured)
  void bridges_at_gap(Block& blk, const std::uint8_t* gap_slot, int n_gap_slots) const {
    for (int q = 0; q < n_gap_slots; ++q) {
      const int m = gap_slot[q];
      const std::size_t k = static_cast<std::size_t>(blk.k[m]);
      const double d = std::sqrt(blk.d2[m]), rs = blk.rs[m];
      BridgeHot& hk = pairs.capillary.hot[k];
      if (hk.ruptured(d - rs)) {
        pairs.clear_bridge(k);
        blk.kind[m] = 2;
      } else {
        const double fc = hk.force(d - rs), inv = 1.0 / d;
        const double lx = blk.lx[m], ly = blk.ly[m], lz = blk.lz[m];
        blk.gx[m] = -fc * lx * inv; blk.gy[m] = -fc * ly * inv; blk.gz[m] = -fc * lz * inv;  // on j, towards i
      }
    }
  }

  // a bridge at a gap: its central force on the spheres (and the sums)
  [[gnu::always_inline]] void scatter_gap_bridge(const Block& blk, int m, bool boundary,
                                                 force_pass_detail::ChunkSums& s) const {
    const std::size_t k = static_cast<std::size_t>(blk.k[m]);
    const double fx = blk.gx[m], fy = blk.gy[m], fz = blk.gz[m];
    SphereLoad& A = loads[blk.i[m]];
    A.fx -= fx; A.fy -= fy; A.fz -= fz;
    if (!boundary) {
      SphereLoad& B = loads[blk.j[m]];
      B.fx += fx; B.fy += fy; B.fz += fz;
    } else {
      if (write_out) {
        Pairs::Out o;
        o.fx = fx; o.fy = fy; o.fz = fz;
        pairs.out[k] = o;
      }
      Pairs::BoundaryOut bo;
      bo.fx = fx; bo.fy = fy; bo.fz = fz;
      pairs.bout[static_cast<std::size_t>(pairs.bpos[k])] = bo;
    }
    if constexpr (Stress) {
      const double fl[3] = {fx, fy, fz}, ll[3] = {blk.lx[m], blk.ly[m], blk.lz[m]};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) s.sigma_cap[3 * a + b] += fl[a] * ll[b];
      s.n_bridges += 1.0;
    }
  }

  void scatter(const Block& blk, force_pass_detail::ChunkWork& w) const {
    // the sums accumulate in a local copy: the stores into the pair and sphere arrays cannot alias
    // it, so its accumulators stay in registers through the block (the same additions in the same
    // order as into w.sums)
    force_pass_detail::ChunkSums sums = w.sums;
    for (int m = 0; m < w.cnt; ++m) {
      const std::size_t k = static_cast<std::size_t>(blk.k[m]);
      const bool boundary = static_cast<std::size_t>(blk.j[m]) >= w.jend;
      if constexpr (kWet) {
        if (blk.kind[m] == 2) continue;  // ruptured in this pass
        if (blk.kind[m]) {
          scatter_gap_bridge(blk, m, boundary, sums);
          continue;
        }
      }
      scatter_contact(blk, m, k, boundary, sums);
    }
    w.sums = sums;
  }

  static double shear_force(const double* history, const double* force, int m) {
    if constexpr (Model::tangential_type::history_is_force) return history[m];
    else return force[m];
  }

  [[gnu::always_inline]] void scatter_contact(const Block& blk, int m, std::size_t k, bool boundary,
                                              force_pass_detail::ChunkSums& s) const {
    const double fx = blk.fx[m], fy = blk.fy[m], fz = blk.fz[m];
    const double cx = blk.cx[m], cy = blk.cy[m], cz = blk.cz[m], h = blk.h[m], fnm = blk.fn[m];
    const double nx = blk.npx[m], ny = blk.npy[m], nz = blk.npz[m];
    pairs.fs[0][k] = blk.Fx[m]; pairs.fs[1][k] = blk.Fy[m]; pairs.fs[2][k] = blk.Fz[m];
    pairs.nprev[0][k] = nx; pairs.nprev[1][k] = ny; pairs.nprev[2][k] = nz;
    [[maybe_unused]] double Mx = 0.0, My = 0.0, Mz = 0.0;
    if constexpr (kRolling) {
      Mx = blk.Mx[m]; My = blk.My[m]; Mz = blk.Mz[m];
      pairs.rolling[0][k] = Mx; pairs.rolling[1][k] = My; pairs.rolling[2][k] = Mz;
    }
    const double ai = blk.ri[m] - h, aj = blk.rj[m] - h;
    SphereLoad& A = loads[blk.i[m]];
    A.fx -= fx; A.fy -= fy; A.fz -= fz;
    A.tx -= ai * cx; A.ty -= ai * cy; A.tz -= ai * cz;
    if constexpr (kRolling) { A.tx += Mx; A.ty += My; A.tz += Mz; }
    if (!boundary) {
      SphereLoad& B = loads[blk.j[m]];
      B.fx += fx; B.fy += fy; B.fz += fz;
      B.tx -= aj * cx; B.ty -= aj * cy; B.tz -= aj * cz;
      if constexpr (kRolling) { B.tx -= Mx; B.ty -= My; B.tz -= Mz; }
    } else if constexpr (kRolling) {
      pairs.bout[static_cast<std::size_t>(pairs.bpos[k])] =
          Pairs::BoundaryOut{fx, fy, fz, aj * cx + Mx, aj * cy + My, aj * cz + Mz};
    } else {
      pairs.bout[static_cast<std::size_t>(pairs.bpos[k])] = Pairs::BoundaryOut{fx, fy, fz, aj * cx, aj * cy, aj * cz};
    }
    if constexpr (Stress) {  // (Pairs::out is read only after a pass with the sums: VTK, Python)
      if (write_out) {
        Pairs::Out o;
        o.fx = fx; o.fy = fy; o.fz = fz; o.fn = fnm;
        pairs.out[k] = o;
      }
      const double kn = Model::normal_type::stiffness(pairs.kn[k], 2.0 * h);
      const double fcap = blk.fcap[m];
      const double lx = blk.lx[m], ly = blk.ly[m], lz = blk.lz[m];
      const double nl[3] = {fnm * nx, fnm * ny, fnm * nz};
      const double tl[3] = {shear_force(blk.Fx, blk.sx, m), shear_force(blk.Fy, blk.sy, m),
                            shear_force(blk.Fz, blk.sz, m)};
      const double ll[3] = {lx, ly, lz};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) { s.sigma_n[3 * a + b] += nl[a] * ll[b]; s.sigma_t[3 * a + b] += tl[a] * ll[b]; }
      s.stiff[0] += kn * lx * lx * nx * nx;
      s.stiff[1] += kn * ly * ly * ny * ny;
      s.stiff[2] += kn * lz * lz * nz * nz;
      s.sum_fc += std::sqrt((fx + fcap * nx) * (fx + fcap * nx) + (fy + fcap * ny) * (fy + fcap * ny) +
                            (fz + fcap * nz) * (fz + fcap * nz));
      s.n_contacts += 1.0;
      if constexpr (kWet) {
        if (pairs.bridge[k]) {
          const double fl[3] = {-fcap * nx, -fcap * ny, -fcap * nz};
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) s.sigma_cap[3 * a + b] += fl[a] * ll[b];
          s.n_bridges += 1.0;
        }
      }
    }
  }
};

// The pair pass of one chunk: each pair's branch vector, touching or not, the contact made or
// lost, (wet) a bridge formed at contact; the kept pairs go to the block, flushed when full.
template <class Model, bool Stress, bool Diag>
struct PairPass {
  static constexpr bool kWet = Model::capillary_type::active;
  const Model& model;
  Pairs& pairs;
  const PackedPosition* __restrict positions;
  double cell[9];  // H, row by row

  void operator()(std::size_t a0, std::size_t a1, force_pass_detail::Block& blk, force_pass_detail::ChunkWork& w,
                  const BlockFlush<Model, Stress>& flush, const force_pass_detail::BlockConsts& bc) const {
    // the pass's members and the pair arrays as locals: the byte stores into the block may alias
    // anything reached through `this` or `pairs`, which would be reloaded after each of them
    const PackedPosition* __restrict pos = positions;
    const double h00 = cell[0], h01 = cell[1], h02 = cell[2], h10 = cell[3], h11 = cell[4], h12 = cell[5],
                 h20 = cell[6], h21 = cell[7], h22 = cell[8];
    const std::int32_t* __restrict ioff = pairs.ioff.data();
    const Pairs::PartnerImage* __restrict partner = pairs.partner.data();
    std::uint8_t* __restrict touch = pairs.touching.data();
    [[maybe_unused]] const std::uint8_t* __restrict bridge = pairs.bridge.data();
    [[maybe_unused]] const BridgeHot* __restrict hot = pairs.capillary.hot.data();
    [[maybe_unused]] bool form_on_contact = false;
    [[maybe_unused]] const munsat::SceneLookup* lookup = nullptr;
    if constexpr (kWet) {
      form_on_contact = model.capillary.form_on_contact;
      lookup = model.capillary.lookup;
    }
    const PackedVelocity* __restrict vel = flush.vel;
    const SphereLoad* __restrict load = flush.loads;
    const std::size_t k_last = pairs.partner.empty() ? 0 : pairs.partner.size() - 1;
    int cnt = w.cnt;
    for (std::size_t i = a0; i < a1; ++i) {
      const PackedPosition Pi = pos[i];
      const std::size_t kb = static_cast<std::size_t>(ioff[i]), ke = static_cast<std::size_t>(ioff[i + 1]);
      for (std::size_t k = kb; k < ke; ++k) {
        {  // the partner kPartnerAhead pairs on: its kinematics (here and at the flush) and its load
          const int ja = partner[std::min(k + force_pass_detail::kPartnerAhead, k_last)].j;
          __builtin_prefetch(pos + ja);
          __builtin_prefetch(vel + ja);
          __builtin_prefetch(load + ja, 1);
        }
        const Pairs::PartnerImage jk = partner[k];
        const int j = jk.j;
        const PackedPosition Pj = pos[j];
        const double dx = Pj.sx - Pi.sx + static_cast<double>(jk.sx), dy = Pj.sy - Pi.sy + static_cast<double>(jk.sy),
                     dz = Pj.sz - Pi.sz + static_cast<double>(jk.sz);
        // Diag: H and L diagonal (orthogonal cell, diagonal velocity gradient: every stage type),
        // the off-diagonal products are exact zeros and are skipped
        const double lx = Diag ? h00 * dx : h00 * dx + h01 * dy + h02 * dz;
        const double ly = Diag ? h11 * dy : h10 * dx + h11 * dy + h12 * dz;
        const double lz = Diag ? h22 * dz : h20 * dx + h21 * dy + h22 * dz;
        const double d2 = lx * lx + ly * ly + lz * lz;
        const double ri = Pi.r, rj = Pj.r, rs = ri + rj;
        // the slot is filled for every pair and kept (cnt advances) only for a contact: no
        // data-dependent branch on touching / not touching
        const bool tnow = d2 < rs * rs;
        const std::uint8_t was = touch[k];
        const int m = cnt;
        blk.k[m] = static_cast<std::int32_t>(k); blk.i[m] = static_cast<std::int32_t>(i); blk.j[m] = j;
        blk.kind[m] = 0; blk.was[m] = was;
        blk.lx[m] = lx; blk.ly[m] = ly; blk.lz[m] = lz; blk.d2[m] = d2; blk.rs[m] = rs;
        blk.ri[m] = ri; blk.rj[m] = rj;
        if (was != static_cast<std::uint8_t>(tnow)) {  // contact made or lost (rare)
          touch[k] = static_cast<std::uint8_t>(tnow);
          if (!tnow) contact_lost(k);
        }
        if constexpr (kWet) {
          // one small integer, so that no branch depends on the touching test alone (2 touching
          // without a bridge: form one; 1 a bridge at a gap; 0 and 3 need nothing here)
          const int code = 2 * static_cast<int>(tnow) + static_cast<int>(bridge[k] != 0);
          if (code == 2 && form_on_contact) pairs.set_bridge(k, lookup->pair(ri, rj));
          if (code == 1) {
            // a bridge at a gap: evaluated at the block's flush (rupture test and force), by
            // which time its hot state, prefetched now, has arrived
            __builtin_prefetch(&hot[k]);  // one cache line (BridgeHot is 64 bytes, aligned)
            blk.kind[m] = 1;
            if (++cnt == force_pass_detail::kBlock) {
              w.cnt = cnt;
              flush.template operator()<Diag>(blk, w, bc);
              cnt = 0;
            }
            continue;
          }
        }
        cnt += static_cast<int>(tnow);
        if (cnt == force_pass_detail::kBlock) {
          w.cnt = cnt;
          flush.template operator()<Diag>(blk, w, bc);
          cnt = 0;
        }
      }
    }
    w.cnt = cnt;
  }

  void contact_lost(std::size_t k) const {
    pairs.fs[0][k] = pairs.fs[1][k] = pairs.fs[2][k] = 0.0;
    if constexpr (Model::rolling_type::active) pairs.rolling[0][k] = pairs.rolling[1][k] = pairs.rolling[2][k] = 0.0;
    pairs.out[k] = Pairs::Out{};
    if (pairs.bpos[k] >= 0) pairs.bout[static_cast<std::size_t>(pairs.bpos[k])] = Pairs::BoundaryOut{};
  }
};

// The sum of |F_i| (unbalanced force) over the spheres of chunks [a0, a1), each total with its
// boundary pairs' contributions added in CSR order. Asked for them (particle_forces), the totals
// are also written to the loads and to Particles::f / t; otherwise the loads are left without
// them, and the integrator adds them again as it reads the forces (the same additions), which
// spares a write of every sphere's load.
inline double add_boundary_pairs(std::size_t a0, std::size_t a1, const Pairs& pairs, SphereLoad* __restrict loads,
                                 Particles& p, bool particle_forces) {
  double u = 0.0;
  for (std::size_t i = a0; i < a1; ++i) {
    const SphereLoad A = with_boundary_pairs(loads[i], i, pairs);
    if (particle_forces) {
      loads[i] = A;
      p.f[0][i] = A.fx; p.f[1][i] = A.fy; p.f[2][i] = A.fz;
      p.t[0][i] = A.tx; p.t[1][i] = A.ty; p.t[2][i] = A.tz;
    }
    u += std::sqrt(A.fx * A.fx + A.fy * A.fy + A.fz * A.fz);
  }
  return u;
}

template <class Model, bool Stress, bool Diag>
void ForcePass::kernel(const Model& model, Particles& p, Pairs& pairs, const CellMotion& cell, KinematicsSnapshot& kin,
                       Sums& sums, double& unbalanced) {
  using force_pass_detail::ChunkSums;
  const std::size_t n = p.size();
  const Mat3& H = cell.H;
  const Mat3& L = cell.L;
  loads.resize(n);
  if (pairs.ioff.size() != n + 1 || pairs.partner.size() != pairs.size()) index_pairs(n, pairs);
  std::array<ChunkSums, kPartChunks> chunk_sums{};
  std::array<double, kPartChunks> unb{};
  std::array<std::exception_ptr, kPartChunks> errors{};
  const force_pass_detail::BlockConsts bc{cell.dt, L(0, 0), L(0, 1), L(0, 2), L(1, 0), L(1, 1),
                                          L(1, 2), L(2, 0), L(2, 1), L(2, 2)};
  PackedPosition* __restrict KP = kin.pos.data();
  PackedVelocity* __restrict KV = kin.vel.data();
  SphereLoad* __restrict LD = loads.data();
  const BlockFlush<Model, Stress> flush{model, pairs, KV, LD, simd_level(), pair_forces};
  const PairPass<Model, Stress, Diag> pass{
      model, pairs, KP, {H(0, 0), H(0, 1), H(0, 2), H(1, 0), H(1, 1), H(1, 2), H(2, 0), H(2, 1), H(2, 2)}};
  const auto weights = chunk_weights(pairs);
  const bool write_particles = particle_forces;
#pragma omp parallel if (n > 1000)
  {
    const ChunkRange mine = split_chunks<kPartChunks>(weights, omp_get_num_threads(), omp_get_thread_num());
    // pair forces, chunk by chunk: own pairs summed directly, boundary pairs stored
    force_pass_detail::Block blk;  // per thread
    for (int qc = 0; qc < mine.count; ++qc) {
      const int ch = (mine.first + qc) % kPartChunks;
      const std::size_t a0 = n * ch / kPartChunks, a1 = n * (ch + 1) / kPartChunks;
      try {
        for (std::size_t k = a0; k < a1; ++k) LD[k] = SphereLoad{0, 0, 0, 0, 0, 0, 0, 0};
        force_pass_detail::ChunkWork w;
        w.jend = a1;
        pass(a0, a1, blk, w, flush, bc);
        flush.template operator()<Diag>(blk, w, bc);
        if constexpr (Stress) chunk_sums[ch] = w.sums;
      } catch (...) {
        errors[ch] = std::current_exception();  // raised after the parallel region
      }
    }
    // a pass with sums: every sphere's total with its boundary pairs in CSR order (after every
    // chunk has stored them) for the unbalanced force, and the SoA force / torque arrays when
    // asked; otherwise the integrator adds the boundary pairs while it reads the forces
    if constexpr (Stress) {
#pragma omp barrier
      for (int qc = 0; qc < mine.count; ++qc) {
        const int ch = (mine.first + qc) % kPartChunks;
        unb[ch] = add_boundary_pairs(n * ch / kPartChunks, n * (ch + 1) / kPartChunks, pairs, LD, p, write_particles);
      }
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  forces_at = Stress && write_particles ? ForcesAt::kParticlesAndLoads : ForcesAt::kLoadsWithoutBoundary;
  if constexpr (Stress) {
    Sums s;
    const double iv = 1.0 / std::abs(H.determinant());
    for (const ChunkSums& c : chunk_sums) {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          s.sigma_n(a, b) += c.sigma_n[3 * a + b];
          s.sigma_t(a, b) += c.sigma_t[3 * a + b];
        }
      for (int a = 0; a < 3; ++a) s.stiff[a] += c.stiff[a];
      s.sum_fc += c.sum_fc;
      s.n_contacts += static_cast<std::int64_t>(c.n_contacts);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) s.sigma_cap(a, b) += c.sigma_cap[3 * a + b];
      s.n_bridges += static_cast<std::int64_t>(c.n_bridges);
    }
    s.sigma_n *= iv; s.sigma_t *= iv; s.stiff *= iv; s.sigma_cap *= iv;
    s.sigma = s.sigma_n + s.sigma_t;
    sums = s;
    double sf = 0.0;
    for (double a : unb) sf += a;
    const double mean_f = n ? sf / static_cast<double>(n) : 0.0;
    const double mean_c = sums.n_contacts ? sums.sum_fc / static_cast<double>(sums.n_contacts) : 0.0;
    unbalanced = mean_c > 0.0 ? mean_f / mean_c : (mean_f > 0.0 ? 1e300 : 0.0);
  }
}

// The kernels of every model of `laws` with capillary law `capillary` (force_pass_dry.cpp,
// force_pass_wet.cpp): one instantiation per (model, sums wanted, diagonal cell).
template <class Capillary>
void run_models(ForcePass& fp, const ContactLaws& laws, const Capillary& capillary, bool want_sums, bool diag,
                Particles& p, Pairs& pairs, const CellMotion& cell, KinematicsSnapshot& kin, Sums& sums,
                double& unbalanced) {
  laws.visit(capillary, [&](const auto& model) {
    using M = std::decay_t<decltype(model)>;
    if (diag) {
      if (want_sums) fp.kernel<M, true, true>(model, p, pairs, cell, kin, sums, unbalanced);
      else fp.kernel<M, false, true>(model, p, pairs, cell, kin, sums, unbalanced);
    } else {
      if (want_sums) fp.kernel<M, true, false>(model, p, pairs, cell, kin, sums, unbalanced);
      else fp.kernel<M, false, false>(model, p, pairs, cell, kin, sums, unbalanced);
    }
  });
}

}  // namespace munsat::runtime
