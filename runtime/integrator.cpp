#include "runtime/integrator.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/chunk_split.hpp"
#include "runtime/neighbour_list.hpp"
#include "runtime/simd_level.hpp"

namespace munsat::runtime {

namespace {

// The integrator over a tile of up to kTile spheres (structure of arrays in; vectorised, AVX2
// without FMA where available, bitwise the same in every variant).
constexpr int kTile = 64;
struct IntegConsts {
  double dtl, damp, hdt;
  double i00, i01, i02, i10, i11, i12, i20, i21, i22;  // H_new^{-1} dt
  double n00, n01, n02, n10, n11, n12, n20, n21, n22;  // H_new
};
struct alignas(64) Tile {
  alignas(64) double f[3][kTile], t[3][kTile];
  alignas(64) double d2[kTile];
};
inline double sgn(double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); }
template <bool Orient>
inline __attribute__((always_inline)) void tile_body(Tile& tl, int cnt, const IntegConsts& c,
    double* __restrict v0, double* __restrict v1, double* __restrict v2,
    double* __restrict w0, double* __restrict w1, double* __restrict w2,
    double* __restrict s0p, double* __restrict s1p, double* __restrict s2p,
    const double* __restrict r0, const double* __restrict r1, const double* __restrict r2,
    double* __restrict q0, double* __restrict q1, double* __restrict q2, double* __restrict q3,
    const double* __restrict IM, const double* __restrict II) {
  const double dtl = c.dtl, damp = c.damp, hdt = c.hdt;
  const double i00 = c.i00, i01 = c.i01, i02 = c.i02, i10 = c.i10, i11 = c.i11, i12 = c.i12, i20 = c.i20,
               i21 = c.i21, i22 = c.i22;
  const double n00 = c.n00, n01 = c.n01, n02 = c.n02, n10 = c.n10, n11 = c.n11, n12 = c.n12, n20 = c.n20,
               n21 = c.n21, n22 = c.n22;
  double* __restrict V[3] = {v0, v1, v2};
  double* __restrict W[3] = {w0, w1, w2};
#pragma omp simd
  for (int i = 0; i < cnt; ++i) {
    double vv[3], ww[3];
    const double im = IM[i], ii = II[i];
    for (int d = 0; d < 3; ++d) {
      const double f = tl.f[d][i];
      double a = f * im;
      const double v = V[d][i];
      a *= 1.0 - damp * sgn(f * (v + hdt * a));
      vv[d] = v + dtl * a;
      V[d][i] = vv[d];
      const double t = tl.t[d][i];
      double al = t * ii;
      const double w = W[d][i];
      al *= 1.0 - damp * sgn(t * (w + hdt * al));
      ww[d] = w + dtl * al;
      W[d][i] = ww[d];
    }
    const double s0 = s0p[i] + i00 * vv[0] + i01 * vv[1] + i02 * vv[2];
    const double s1 = s1p[i] + i10 * vv[0] + i11 * vv[1] + i12 * vv[2];
    const double s2 = s2p[i] + i20 * vv[0] + i21 * vv[1] + i22 * vv[2];
    s0p[i] = s0; s1p[i] = s1; s2p[i] = s2;
    const double d0 = s0 - r0[i], d1 = s1 - r1[i], d2_ = s2 - r2[i];
    const double x0 = n00 * d0 + n01 * d1 + n02 * d2_, x1 = n10 * d0 + n11 * d1 + n12 * d2_,
                 x2 = n20 * d0 + n21 * d1 + n22 * d2_;
    tl.d2[i] = x0 * x0 + x1 * x1 + x2 * x2;
    if constexpr (Orient) {
      // orientation (output.orientations): first-order quaternion update q += dt/2 (0, w) q,
      // renormalised by one Newton step of 1/sqrt (|q| stays 1 to O(dt^4 w^4))
      const double aw = q0[i], ax = q1[i], ay = q2[i], az = q3[i];
      const double bx = hdt * ww[0], by = hdt * ww[1], bz = hdt * ww[2];
      const double qw = aw - bx * ax - by * ay - bz * az;
      const double qx = ax + bx * aw + by * az - bz * ay;
      const double qy = ay - bx * az + by * aw + bz * ax;
      const double qz = az + bx * ay - by * ax + bz * aw;
      const double qn = 0.5 * (3.0 - (qw * qw + qx * qx + qy * qy + qz * qz));
      q0[i] = qw * qn; q1[i] = qx * qn; q2[i] = qy * qn; q3[i] = qz * qn;
    }
  }
}
#define MUNSAT_TILE_ARGS Tile& tl, int cnt, const IntegConsts& c, double* v0, double* v1, double* v2, \
    double* w0, double* w1, double* w2, double* s0p, double* s1p, double* s2p, const double* r0, \
    const double* r1, const double* r2, double* q0, double* q1, double* q2, double* q3, const double* IM, \
    const double* II
#define MUNSAT_TILE_CALL tl, cnt, c, v0, v1, v2, w0, w1, w2, s0p, s1p, s2p, r0, r1, r2, q0, q1, q2, q3, IM, II
template <bool Orient> void tile_default(MUNSAT_TILE_ARGS) { tile_body<Orient>(MUNSAT_TILE_CALL); }
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
template <bool Orient>
__attribute__((target("sse4.2,popcnt"))) void tile_sse42(MUNSAT_TILE_ARGS) { tile_body<Orient>(MUNSAT_TILE_CALL); }
template <bool Orient>
__attribute__((target("avx2"))) void tile_avx2(MUNSAT_TILE_ARGS) { tile_body<Orient>(MUNSAT_TILE_CALL); }
#else
template <bool Orient> void tile_sse42(MUNSAT_TILE_ARGS) { tile_body<Orient>(MUNSAT_TILE_CALL); }
template <bool Orient> void tile_avx2(MUNSAT_TILE_ARGS) { tile_body<Orient>(MUNSAT_TILE_CALL); }
#endif
using TileFn = void (*)(MUNSAT_TILE_ARGS);
#undef MUNSAT_TILE_ARGS
#undef MUNSAT_TILE_CALL

// The forces of spheres [i0, i1) into the tile: from the force pass's per-sphere loads (adding the
// boundary pairs, in their CSR order, when the pass left that to the integrator), or from p.f / p.t.
void load_tile(Tile& tl, std::size_t i0, std::size_t i1, ForcesAt at, const Particles& p, const Pairs& pairs,
               const SphereLoad* __restrict loads) {
  for (std::size_t i = i0; i < i1; ++i) {
    const std::size_t m = i - i0;
    if (at == ForcesAt::kParticles) {
      for (int d = 0; d < 3; ++d) { tl.f[d][m] = p.f[d][i]; tl.t[d][m] = p.t[d][i]; }
      continue;
    }
    const SphereLoad A = at == ForcesAt::kLoadsWithoutBoundary ? with_boundary_pairs(loads[i], i, pairs) : loads[i];
    tl.f[0][m] = A.fx; tl.f[1][m] = A.fy; tl.f[2][m] = A.fz;
    tl.t[0][m] = A.tx; tl.t[1][m] = A.ty; tl.t[2][m] = A.tz;
  }
}

}  // namespace

double Integrator::step(Particles& p, const Pairs& pairs, const ForcePass& forces, Mat3& H, const Mat3& L, double dt,
                        double damping, bool orientations, KinematicsSnapshot& kin) {
  const std::size_t n = p.size();
  const Mat3 Hn = (Mat3::Identity() + L * dt) * H;
  const Mat3 Hi = Hn.inverse();
  const IntegConsts ic{dt, damping, 0.5 * dt,
                       Hi(0, 0) * dt, Hi(0, 1) * dt, Hi(0, 2) * dt, Hi(1, 0) * dt, Hi(1, 1) * dt, Hi(1, 2) * dt,
                       Hi(2, 0) * dt, Hi(2, 1) * dt, Hi(2, 2) * dt,
                       Hn(0, 0), Hn(0, 1), Hn(0, 2), Hn(1, 0), Hn(1, 1), Hn(1, 2), Hn(2, 0), Hn(2, 1), Hn(2, 2)};
  double* __restrict V[3] = {p.v[0].data(), p.v[1].data(), p.v[2].data()};
  double* __restrict W[3] = {p.w[0].data(), p.w[1].data(), p.w[2].data()};
  double* __restrict S[3] = {p.s[0].data(), p.s[1].data(), p.s[2].data()};
  const double* __restrict R[3] = {p.sref[0].data(), p.sref[1].data(), p.sref[2].data()};
  double* __restrict Q[4] = {p.q[0].data(), p.q[1].data(), p.q[2].data(), p.q[3].data()};
  const double* __restrict IM = p.inv_m.data();
  const double* __restrict II = p.inv_I.data();
  const double* __restrict RR = p.r.data();
  kin.pos.resize(n);
  kin.vel.resize(n);
  PackedPosition* __restrict KP = kin.pos.data();
  PackedVelocity* __restrict KV = kin.vel.data();
  const ForcesAt at = forces.loads.size() == n ? forces.forces_at : ForcesAt::kParticles;
  const SphereLoad* __restrict loads = forces.loads.data();
  const int simd = simd_level();
  const TileFn tile = orientations ? (simd == 2 ? tile_avx2<true> : simd == 1 ? tile_sse42<true> : tile_default<true>)
                                    : (simd == 2 ? tile_avx2<false> : simd == 1 ? tile_sse42<false> : tile_default<false>);
  // the same chunks per thread as the force pass (split_chunks): each thread moves the spheres
  // whose forces it summed, and its caches keep them for the next force pass
  const auto weights = chunk_weights(pairs);
  double maxd2 = 0.0;
  [[maybe_unused]] constexpr double kHuge = std::numeric_limits<double>::infinity();
#pragma omp parallel if (n > 1000) reduction(max : maxd2)
  {
    Tile tl;  // per thread
    const ChunkRange mine = split_chunks<kPartChunks>(weights, omp_get_num_threads(), omp_get_thread_num());
    for (int qc = 0; qc < mine.count; ++qc) {
      const int ch = (mine.first + qc) % kPartChunks;
      const std::size_t a0 = n * ch / kPartChunks, a1 = n * (ch + 1) / kPartChunks;
      for (std::size_t i0 = a0; i0 < a1; i0 += kTile) {
        const std::size_t i1 = std::min(a1, i0 + kTile);
        load_tile(tl, i0, i1, at, p, pairs, loads);
        tile(tl, static_cast<int>(i1 - i0), ic, V[0] + i0, V[1] + i0, V[2] + i0, W[0] + i0, W[1] + i0, W[2] + i0,
             S[0] + i0, S[1] + i0, S[2] + i0, R[0] + i0, R[1] + i0, R[2] + i0, Q[0] + i0, Q[1] + i0, Q[2] + i0,
             Q[3] + i0, IM + i0, II + i0);
        for (std::size_t i = i0; i < i1; ++i) {
          KP[i] = {S[0][i], S[1][i], S[2][i], RR[i]};
          KV[i] = {V[0][i], V[1][i], V[2][i], 0.0, W[0][i], W[1][i], W[2][i], 0.0};
#ifndef MUNSAT_NO_HEALTH_CHECK
          maxd2 = std::max(maxd2, tl.d2[i - i0] <= kHuge ? tl.d2[i - i0] : kHuge);  // NaN counts as huge: the health check sees it
#else
          maxd2 = std::max(maxd2, tl.d2[i - i0]);
#endif
        }
      }
    }
  }
  H = Hn;
  kin.valid = true;
  return std::sqrt(maxd2);
}

}  // namespace munsat::runtime
