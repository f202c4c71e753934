#include "runtime/integrator.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#endif

#include "runtime/chunk_split.hpp"
#include "runtime/neighbour_list.hpp"
#include "runtime/simd_level.hpp"

namespace munsat::runtime {

namespace {

// One sphere a step, on the packed kinematics (position and velocities in one record each, as
// the force pass reads them); the same arithmetic, in the same order, in the scalar and the AVX2
// variant (no FMA), so both give the same bits.
struct IntegConsts {
  double dtl, damp, hdt;
  double i00, i01, i02, i10, i11, i12, i20, i21, i22;  // H_new^{-1} dt
  double n00, n01, n02, n10, n11, n12, n20, n21, n22;  // H_new
};
inline double sgn(double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); }
constexpr double kHuge = std::numeric_limits<double>::infinity();

// The spheres' arrays one step reads or writes besides the packed kinematics.
struct StepArrays {
  const double* sref[3];  // reduced positions at the last list build
  const double* inv_m;
  const double* inv_I;
  double* q[4];           // orientations (written only with Orient)
  const double* f[3];     // forces and torques in Particles (ForcesAt::kParticles)
  const double* t[3];
};

// The largest squared displacement so far with sphere i's (NaN counts as huge: the health check
// sees it).
inline double max_d2(double maxd2, double d2) {
#ifndef MUNSAT_NO_HEALTH_CHECK
  return std::max(maxd2, d2 <= kHuge ? d2 : kHuge);
#else
  return std::max(maxd2, d2);
#endif
}

// Orientation: first-order quaternion update q += dt/2 (0, w) q with the new angular velocity,
// renormalised by one Newton step of 1/sqrt (|q| stays 1 to O(dt^4 w^4)).
inline void rotate(double* const q[4], std::size_t i, double hdt, double wx, double wy, double wz) {
  const double aw = q[0][i], ax = q[1][i], ay = q[2][i], az = q[3][i];
  const double bx = hdt * wx, by = hdt * wy, bz = hdt * wz;
  const double qw = aw - bx * ax - by * ay - bz * az;
  const double qx = ax + bx * aw + by * az - bz * ay;
  const double qy = ay - bx * az + by * aw + bz * ax;
  const double qz = az + bx * ay - by * ax + bz * aw;
  const double qn = 0.5 * (3.0 - (qw * qw + qx * qx + qy * qy + qz * qz));
  q[0][i] = qw * qn; q[1][i] = qx * qn; q[2][i] = qy * qn; q[3][i] = qz * qn;
}

template <bool Orient>
double range_scalar(std::size_t a0, std::size_t a1, ForcesAt at, const Pairs& pairs, const SphereLoad* __restrict loads,
                    PackedPosition* __restrict KP, PackedVelocity* __restrict KV, const StepArrays& A,
                    const IntegConsts& c, double maxd2) {
  for (std::size_t i = a0; i < a1; ++i) {
    double F[3], T[3];
    if (at == ForcesAt::kParticles) {
      for (int d = 0; d < 3; ++d) { F[d] = A.f[d][i]; T[d] = A.t[d][i]; }
    } else {
      const SphereLoad L = at == ForcesAt::kLoadsWithoutBoundary ? with_boundary_pairs(loads[i], i, pairs) : loads[i];
      F[0] = L.fx; F[1] = L.fy; F[2] = L.fz; T[0] = L.tx; T[1] = L.ty; T[2] = L.tz;
    }
    PackedVelocity& V = KV[i];
    PackedPosition& P = KP[i];
    const double im = A.inv_m[i], ii = A.inv_I[i];
    const double v_old[3] = {V.vx, V.vy, V.vz}, w_old[3] = {V.wx, V.wy, V.wz};
    double vv[3], ww[3];
    for (int d = 0; d < 3; ++d) {
      double a = F[d] * im;
      a *= 1.0 - c.damp * sgn(F[d] * (v_old[d] + c.hdt * a));
      vv[d] = v_old[d] + c.dtl * a;
      double al = T[d] * ii;
      al *= 1.0 - c.damp * sgn(T[d] * (w_old[d] + c.hdt * al));
      ww[d] = w_old[d] + c.dtl * al;
    }
    const double s0 = P.sx + c.i00 * vv[0] + c.i01 * vv[1] + c.i02 * vv[2];
    const double s1 = P.sy + c.i10 * vv[0] + c.i11 * vv[1] + c.i12 * vv[2];
    const double s2 = P.sz + c.i20 * vv[0] + c.i21 * vv[1] + c.i22 * vv[2];
    const double d0 = s0 - A.sref[0][i], d1 = s1 - A.sref[1][i], d2 = s2 - A.sref[2][i];
    const double x0 = c.n00 * d0 + c.n01 * d1 + c.n02 * d2, x1 = c.n10 * d0 + c.n11 * d1 + c.n12 * d2,
                 x2 = c.n20 * d0 + c.n21 * d1 + c.n22 * d2;
    P.sx = s0; P.sy = s1; P.sz = s2;
    V = {vv[0], vv[1], vv[2], 0.0, ww[0], ww[1], ww[2], 0.0};
    if constexpr (Orient) rotate(A.q, i, c.hdt, ww[0], ww[1], ww[2]);
    maxd2 = max_d2(maxd2, x0 * x0 + x1 * x1 + x2 * x2);
  }
  return maxd2;
}

#if defined(__GNUC__) && defined(__x86_64__)
// The damped velocity update of the scalar variant in lanes (x, y, z, -), the fourth lane 0:
// a = x inv; a *= 1 - damping sgn(x (u + dt/2 a)); u + dt a.
__attribute__((target("avx2"), always_inline)) inline __m256d damped_avx2(__m256d x, __m256d u, __m256d inv,
                                                                         __m256d damp, __m256d hdt, __m256d dtl) {
  const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
  __m256d a = _mm256_mul_pd(x, inv);
  const __m256d g = _mm256_mul_pd(x, _mm256_add_pd(u, _mm256_mul_pd(hdt, a)));
  const __m256d sg = _mm256_sub_pd(_mm256_and_pd(_mm256_cmp_pd(g, zero, _CMP_GT_OQ), one),
                                   _mm256_and_pd(_mm256_cmp_pd(g, zero, _CMP_LT_OQ), one));
  a = _mm256_mul_pd(a, _mm256_sub_pd(one, _mm256_mul_pd(damp, sg)));
  return _mm256_blend_pd(_mm256_add_pd(u, _mm256_mul_pd(dtl, a)), zero, 8);
}

// Lanes (x, y, z, -): the fourth lane of the velocities is kept 0 and that of the position is the
// radius, as the force pass packs them.
template <bool Orient>
__attribute__((target("avx2"))) double range_avx2(std::size_t a0, std::size_t a1, ForcesAt at, const Pairs& pairs,
                                                  const SphereLoad* __restrict loads, PackedPosition* __restrict KP,
                                                  PackedVelocity* __restrict KV, const StepArrays& A,
                                                  const IntegConsts& c, double maxd2) {
  const __m256d damp = _mm256_set1_pd(c.damp), hdt = _mm256_set1_pd(c.hdt), dtl = _mm256_set1_pd(c.dtl);
  const __m256d C0 = _mm256_set_pd(0.0, c.i20, c.i10, c.i00), C1 = _mm256_set_pd(0.0, c.i21, c.i11, c.i01),
                C2 = _mm256_set_pd(0.0, c.i22, c.i12, c.i02);
  const __m256d N0 = _mm256_set_pd(0.0, c.n20, c.n10, c.n00), N1 = _mm256_set_pd(0.0, c.n21, c.n11, c.n01),
                N2 = _mm256_set_pd(0.0, c.n22, c.n12, c.n02);
  const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
  for (std::size_t i = a0; i < a1; ++i) {
    __m256d F, T;
    if (at == ForcesAt::kParticles) {
      F = _mm256_set_pd(0.0, A.f[2][i], A.f[1][i], A.f[0][i]);
      T = _mm256_set_pd(0.0, A.t[2][i], A.t[1][i], A.t[0][i]);
    } else {
      // plain loads (a masked load that misses the cache stalls here): the fourth lanes, the
      // torque's x and the padding, are blended out of the result
      F = _mm256_load_pd(&loads[i].fx);
      T = _mm256_loadu_pd(&loads[i].tx);
      if (at == ForcesAt::kLoadsWithoutBoundary)
        for (std::int32_t e = pairs.boff[i]; e < pairs.boff[i + 1]; ++e) {
          const Pairs::BoundaryOut& o = pairs.bout[static_cast<std::size_t>(e)];
          F = _mm256_add_pd(F, _mm256_maskload_pd(&o.fx, xyz));
          T = _mm256_sub_pd(T, _mm256_maskload_pd(&o.tx, xyz));
        }
    }
    const __m256d Vn = damped_avx2(F, _mm256_load_pd(&KV[i].vx), _mm256_set1_pd(A.inv_m[i]), damp, hdt, dtl);
    const __m256d Wn = damped_avx2(T, _mm256_load_pd(&KV[i].wx), _mm256_set1_pd(A.inv_I[i]), damp, hdt, dtl);
    const __m256d S = _mm256_load_pd(&KP[i].sx);
    __m256d Sn = _mm256_add_pd(S, _mm256_mul_pd(C0, _mm256_permute4x64_pd(Vn, 0x00)));
    Sn = _mm256_add_pd(Sn, _mm256_mul_pd(C1, _mm256_permute4x64_pd(Vn, 0x55)));
    Sn = _mm256_blend_pd(_mm256_add_pd(Sn, _mm256_mul_pd(C2, _mm256_permute4x64_pd(Vn, 0xAA))), S, 8);
    const __m256d D = _mm256_sub_pd(Sn, _mm256_set_pd(0.0, A.sref[2][i], A.sref[1][i], A.sref[0][i]));
    __m256d X = _mm256_add_pd(_mm256_mul_pd(N0, _mm256_permute4x64_pd(D, 0x00)),
                              _mm256_mul_pd(N1, _mm256_permute4x64_pd(D, 0x55)));
    X = _mm256_add_pd(X, _mm256_mul_pd(N2, _mm256_permute4x64_pd(D, 0xAA)));
    const __m256d XX = _mm256_mul_pd(X, X);
    const __m128d lo = _mm256_castpd256_pd128(XX), hi = _mm256_extractf128_pd(XX, 1);
    const double d2 = _mm_cvtsd_f64(_mm_add_sd(_mm_add_sd(lo, _mm_unpackhi_pd(lo, lo)), hi));
    _mm256_store_pd(&KV[i].vx, Vn);
    _mm256_store_pd(&KV[i].wx, Wn);
    _mm256_store_pd(&KP[i].sx, Sn);
    if constexpr (Orient) {
      alignas(32) double w[4];
      _mm256_store_pd(w, Wn);
      rotate(A.q, i, c.hdt, w[0], w[1], w[2]);
    }
    maxd2 = max_d2(maxd2, d2);
  }
  return maxd2;
}
#else
template <bool Orient>
double range_avx2(std::size_t a0, std::size_t a1, ForcesAt at, const Pairs& pairs, const SphereLoad* __restrict loads,
                  PackedPosition* __restrict KP, PackedVelocity* __restrict KV, const StepArrays& A,
                  const IntegConsts& c, double maxd2) {
  return range_scalar<Orient>(a0, a1, at, pairs, loads, KP, KV, A, c, maxd2);
}
#endif
using RangeFn = double (*)(std::size_t, std::size_t, ForcesAt, const Pairs&, const SphereLoad*, PackedPosition*,
                           PackedVelocity*, const StepArrays&, const IntegConsts&, double);

}  // namespace

double Integrator::step(Particles& p, const Pairs& pairs, const ForcePass& forces, Mat3& H, const Mat3& L, double dt,
                        double damping, bool orientations, KinematicsSnapshot& kin) {
  const std::size_t n = p.size();
  if (!kin.valid) pack_kinematics(p, kin);  // the spheres were changed since the force pass
  const Mat3 Hn = (Mat3::Identity() + L * dt) * H;
  const Mat3 Hi = Hn.inverse();
  const IntegConsts ic{dt, damping, 0.5 * dt,
                       Hi(0, 0) * dt, Hi(0, 1) * dt, Hi(0, 2) * dt, Hi(1, 0) * dt, Hi(1, 1) * dt, Hi(1, 2) * dt,
                       Hi(2, 0) * dt, Hi(2, 1) * dt, Hi(2, 2) * dt,
                       Hn(0, 0), Hn(0, 1), Hn(0, 2), Hn(1, 0), Hn(1, 1), Hn(1, 2), Hn(2, 0), Hn(2, 1), Hn(2, 2)};
  const StepArrays arrays{{p.sref[0].data(), p.sref[1].data(), p.sref[2].data()}, p.inv_m.data(), p.inv_I.data(),
                          {p.q[0].data(), p.q[1].data(), p.q[2].data(), p.q[3].data()},
                          {p.f[0].data(), p.f[1].data(), p.f[2].data()}, {p.t[0].data(), p.t[1].data(), p.t[2].data()}};
  PackedPosition* __restrict KP = kin.pos.data();
  PackedVelocity* __restrict KV = kin.vel.data();
  const ForcesAt at = forces.loads.size() == n ? forces.forces_at : ForcesAt::kParticles;
  const SphereLoad* __restrict loads = forces.loads.data();
  const bool avx2 = simd_level() == 2;
  const RangeFn range = orientations ? (avx2 ? range_avx2<true> : range_scalar<true>)
                                     : (avx2 ? range_avx2<false> : range_scalar<false>);
  // the same chunks per thread as the force pass (split_chunks): each thread moves the spheres
  // whose forces it summed, and its caches keep them for the next force pass
  const auto weights = chunk_weights(pairs);
  double maxd2 = 0.0;
#pragma omp parallel if (n > 1000) reduction(max : maxd2)
  {
    const ChunkRange mine = split_chunks<kPartChunks>(weights, omp_get_num_threads(), omp_get_thread_num());
    for (int qc = 0; qc < mine.count; ++qc) {
      const int ch = (mine.first + qc) % kPartChunks;
      const std::size_t a0 = n * ch / kPartChunks, a1 = n * (ch + 1) / kPartChunks;
      maxd2 = range(a0, a1, at, pairs, loads, KP, KV, arrays, ic, maxd2);
    }
  }
  H = Hn;
  kin.ahead = true;
  return std::sqrt(maxd2);
}

}  // namespace munsat::runtime
