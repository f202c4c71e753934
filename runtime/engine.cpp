#include "runtime/engine.hpp"

#include <omp.h>

#include <type_traits>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace munsat::runtime {

namespace {
constexpr double kPi = 3.14159265358979323846;
inline double sgn(double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); }
}  // namespace

void Particles::resize(std::size_t n) {
  for (auto* a : {&s, &v, &w, &f, &t, &sref})
    for (auto& c : *a) c.resize(n, 0.0);
  for (auto& c : q) c.resize(n, 0.0);
  r.resize(n); m.resize(n); inv_m.resize(n); inv_I.resize(n); id.resize(n);
}

void Particles::add(const Vec3& s_, double radius, double density, std::int64_t ident) {
  const std::size_t k = size();
  resize(k + 1);
  for (int d = 0; d < 3; ++d) s[d][k] = s_[d];
  q[0][k] = 1.0;
  r[k] = radius;
  m[k] = 4.0 / 3.0 * kPi * radius * radius * radius * density;
  inv_m[k] = 1.0 / m[k];
  inv_I[k] = 1.0 / (0.4 * m[k] * radius * radius);
  id[k] = ident;
}

void Pairs::resize(std::size_t n) {
  i.resize(n); j.resize(n); kn.resize(n);
  for (auto* a : {&shift, &fs, &nprev})
    for (auto& x : *a) x.resize(n, 0.0);
  touching.resize(n, 0); bridge.resize(n, 0);
  out.resize(n);
}

void Engine::set_params(const EngineParams& ep) {
  par = ep;
  model.tangential.ratio = ep.stiffness_ratio;
  model.tangential.tan_phi = ep.tan_phi;
}

void Engine::set_friction_deg(double deg) {
  par.tan_phi = std::tan(deg * kPi / 180.0);
  model.tangential.tan_phi = par.tan_phi;
}

double Engine::r_max() const {
  return p.size() ? *std::max_element(p.r.begin(), p.r.end()) : 0.0;
}
double Engine::r_mean() const {
  if (!p.size()) return 0.0;
  return std::accumulate(p.r.begin(), p.r.end(), 0.0) / static_cast<double>(p.size());
}

double Engine::critical_dt() const {
  if (!p.size()) return 0.0;
  const double mmin = *std::min_element(p.m.begin(), p.m.end());
  const double rm = r_max();
  const double knmax = LinearNormal::stiffness(par.young, rm, rm);
  const double ksmax = par.stiffness_ratio * knmax;
  double t = std::sqrt(mmin / knmax);
  if (ksmax > 0.0) t = std::min(t, std::sqrt(mmin / (3.5 * ksmax)));
  return t;
}

void Engine::update_dt() { dt = par.dt_fixed > 0.0 ? par.dt_fixed : par.dt_fraction * critical_dt(); }

bool Engine::list_invalid() const {
  if (need_build) return true;
  const Mat3 E = H * Href.inverse() - Mat3::Identity();
  const double cut = 2.0 * rmax_cache_ + par.gap + skin_cache_;
  return 2.0 * max_disp + E.norm() * cut > skin_cache_;
}

void Engine::materialize_forces() {
  if (ft_state_ != 1) return;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    FT A = ft_[i];
    for (std::int32_t e = pairs.boff[i]; e < pairs.boff[i + 1]; ++e) {
      const Pairs::BOut& o = pairs.bout[static_cast<std::size_t>(e)];
      A.fx += o.fx; A.fy += o.fy; A.fz += o.fz;
      A.tx -= o.tx; A.ty -= o.ty; A.tz -= o.tz;
    }
    p.f[0][i] = A.fx; p.f[1][i] = A.fy; p.f[2][i] = A.fz;
    p.t[0][i] = A.tx; p.t[1][i] = A.ty; p.t[2][i] = A.tz;
  }
  ft_state_ = 0;
}

void Engine::build_list() {
  materialize_forces();
  ft_state_ = 0;
  const std::size_t n = p.size();
  rmax_cache_ = r_max();
  skin_cache_ = skin();
  // wrap into the primary cell
  for (int d = 0; d < 3; ++d)
    for (std::size_t k = 0; k < n; ++k) {
      double& x = p.s[d][k];
      x -= std::floor(x);
      if (x >= 1.0) x = 0.0;
    }
  const double skin_ = skin_cache_;
  const double cut = 2.0 * rmax_cache_ + par.gap + skin_;
  const double V = volume();
  std::array<int, 3> nb{};
  bool brute = false;
  for (int d = 0; d < 3; ++d) {
    const Vec3 a = H.col((d + 1) % 3), b = H.col((d + 2) % 3);
    const double width = V / a.cross(b).norm();
    double nbd = std::floor(width / cut);
    nbd = std::min(nbd, 1024.0);
    nb[d] = std::max(1, static_cast<int>(nbd));
    if (nb[d] < 3) brute = true;
  }
  while (!brute && static_cast<double>(nb[0]) * nb[1] * nb[2] > 8.0 * static_cast<double>(n) + 64.0) {
    const int d = static_cast<int>(std::max_element(nb.begin(), nb.end()) - nb.begin());
    nb[d] = std::max(3, nb[d] / 2 + 1);
    if (nb[0] == 3 && nb[1] == 3 && nb[2] == 3) break;
  }
  const std::size_t nbins = brute ? 1 : static_cast<std::size_t>(nb[0]) * nb[1] * nb[2];
  auto bin_of = [&](std::size_t k, int d) {
    int b = static_cast<int>(p.s[d][k] * nb[d]);
    return std::min(std::max(b, 0), nb[d] - 1);
  };
  // spatial sort (counting sort by bin): perm[new] = old
  std::vector<std::int32_t> perm(n), inv(n);
  std::vector<std::size_t> start(nbins + 1, 0);
  std::vector<std::size_t> binidx(n, 0);
  if (!brute) {
    for (std::size_t k = 0; k < n; ++k) {
      binidx[k] = (static_cast<std::size_t>(bin_of(k, 0)) * nb[1] + bin_of(k, 1)) * nb[2] + bin_of(k, 2);
      ++start[binidx[k] + 1];
    }
    for (std::size_t b = 0; b < nbins; ++b) start[b + 1] += start[b];
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) perm[fill[binidx[k]]++] = static_cast<std::int32_t>(k);
  } else {
    std::iota(perm.begin(), perm.end(), 0);
    start[1] = n;
  }
  for (std::size_t k = 0; k < n; ++k) inv[perm[k]] = static_cast<std::int32_t>(k);
  {
    std::vector<double> tmp(n);
    auto apply = [&](std::vector<double>& a) {
      for (std::size_t k = 0; k < n; ++k) tmp[k] = a[perm[k]];
      a.swap(tmp);
    };
    for (auto* arr : {&p.s, &p.v, &p.w, &p.f, &p.t})
      for (auto& c : *arr) apply(c);
    for (auto& c : p.q) apply(c);
    apply(p.r); apply(p.m); apply(p.inv_m); apply(p.inv_I);
    std::vector<std::int64_t> ti(n);
    for (std::size_t k = 0; k < n; ++k) ti[k] = p.id[perm[k]];
    p.id.swap(ti);
  }
  for (int d = 0; d < 3; ++d) p.sref[d] = p.s[d];
  Href = H;
  max_disp = 0.0;

  // history of the old list, keyed by new indices
  struct Old { std::uint64_t key; std::int32_t idx; bool flip; };
  std::vector<Old> old;
  old.reserve(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!pairs.touching[k] && !pairs.bridge[k]) continue;
    std::int32_t a = inv[pairs.i[k]], b = inv[pairs.j[k]];
    bool flip = false;
    if (a > b) { std::swap(a, b); flip = true; }
    old.push_back({(static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b),
                   static_cast<std::int32_t>(k), flip});
  }
  std::sort(old.begin(), old.end(), [](const Old& x, const Old& y) { return x.key < y.key; });

  // candidate pairs, per fixed chunk of particles, concatenated in order
  struct Cand { std::int32_t i, j; std::int8_t sx, sy, sz; };
  std::vector<std::vector<Cand>> chunks(kChunks);
  const Mat3 Hc = H;
  const double gap = par.gap;
#pragma omp parallel for schedule(static) if (n > 2000)
  for (int c = 0; c < kChunks; ++c) {
    const std::size_t b0 = n * c / kChunks, b1 = n * (c + 1) / kChunks;
    auto& out = chunks[c];
    auto test = [&](std::size_t i, std::size_t j, int sx, int sy, int sz) {
      const Vec3 ds(p.s[0][j] + sx - p.s[0][i], p.s[1][j] + sy - p.s[1][i], p.s[2][j] + sz - p.s[2][i]);
      const double rc = p.r[i] + p.r[j] + gap + skin_;
      if ((Hc * ds).squaredNorm() < rc * rc)
        out.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j),
                       static_cast<std::int8_t>(sx), static_cast<std::int8_t>(sy),
                       static_cast<std::int8_t>(sz)});
    };
    for (std::size_t i = b0; i < b1; ++i) {
      if (brute) {
        for (std::size_t j = i + 1; j < n; ++j) {
          int best[3] = {0, 0, 0};
          double bd = 1e300;
          int base[3];
          for (int d = 0; d < 3; ++d) base[d] = -static_cast<int>(std::lround(p.s[d][j] - p.s[d][i]));
          for (int ax = -1; ax <= 1; ++ax)
            for (int ay = -1; ay <= 1; ++ay)
              for (int az = -1; az <= 1; ++az) {
                const Vec3 ds(p.s[0][j] + base[0] + ax - p.s[0][i], p.s[1][j] + base[1] + ay - p.s[1][i],
                              p.s[2][j] + base[2] + az - p.s[2][i]);
                const double dd = (Hc * ds).squaredNorm();
                if (dd < bd) { bd = dd; best[0] = base[0] + ax; best[1] = base[1] + ay; best[2] = base[2] + az; }
              }
          test(i, j, best[0], best[1], best[2]);
        }
        continue;
      }
      const int bx = bin_of(i, 0), by = bin_of(i, 1), bz = bin_of(i, 2);
      for (int dx = -1; dx <= 1; ++dx) {
        int cx = bx + dx, sx = 0;
        if (cx < 0) { cx += nb[0]; sx = -1; } else if (cx >= nb[0]) { cx -= nb[0]; sx = 1; }
        for (int dy = -1; dy <= 1; ++dy) {
          int cy = by + dy, sy = 0;
          if (cy < 0) { cy += nb[1]; sy = -1; } else if (cy >= nb[1]) { cy -= nb[1]; sy = 1; }
          for (int dz = -1; dz <= 1; ++dz) {
            int cz = bz + dz, sz = 0;
            if (cz < 0) { cz += nb[2]; sz = -1; } else if (cz >= nb[2]) { cz -= nb[2]; sz = 1; }
            const std::size_t b = (static_cast<std::size_t>(cx) * nb[1] + cy) * nb[2] + cz;
            for (std::size_t j = std::max(start[b], i + 1); j < start[b + 1]; ++j) test(i, j, sx, sy, sz);
          }
        }
      }
    }
  }
  std::size_t total = 0;
  for (auto& c : chunks) total += c.size();
  Pairs np_;
  np_.resize(total);
  if (wet) np_.size_wet();
  {
    std::size_t k = 0;
    for (auto& ch : chunks)
      for (auto& cd : ch) {
        np_.i[k] = cd.i; np_.j[k] = cd.j;
        np_.shift[0][k] = cd.sx; np_.shift[1][k] = cd.sy; np_.shift[2][k] = cd.sz;
        np_.kn[k] = LinearNormal::stiffness(par.young, p.r[cd.i], p.r[cd.j]);
        if (!old.empty()) {
          const std::uint64_t key = (static_cast<std::uint64_t>(cd.i) << 32) | static_cast<std::uint32_t>(cd.j);
          auto it = std::lower_bound(old.begin(), old.end(), key,
                                     [](const Old& o, std::uint64_t kk) { return o.key < kk; });
          if (it != old.end() && it->key == key) {
            const double sg = it->flip ? -1.0 : 1.0;
            for (int d = 0; d < 3; ++d) {
              np_.fs[d][k] = sg * pairs.fs[d][it->idx];
              np_.nprev[d][k] = sg * pairs.nprev[d][it->idx];
            }
            np_.touching[k] = pairs.touching[it->idx];
            np_.bridge[k] = pairs.bridge[it->idx];
            if (wet && np_.bridge[k]) {  // the bridge survives the rebuild
              np_.pb[k] = pairs.pb[it->idx];
              np_.fcap0[k] = pairs.fcap0[it->idx];
              np_.hot[k] = pairs.hot[it->idx];
            }
          }
        }
        ++k;
      }
  }
  pairs = std::move(np_);
  index_pairs();
  kin_valid_ = false;
  need_build = false;
  ++n_rebuilds;
}

void Engine::index_pairs() {
  const std::size_t n = p.size(), total = pairs.size();
  Pairs& q = pairs;
  q.off.assign(n + 1, 0);
  for (std::size_t k = 0; k < total; ++k) { ++q.off[q.i[k] + 1]; ++q.off[q.j[k] + 1]; }
  for (std::size_t k = 0; k < n; ++k) q.off[k + 1] += q.off[k];
  q.ent.resize(2 * total);
  {
    std::vector<std::int32_t> fill(q.off.begin(), q.off.end() - 1);
    for (std::size_t k = 0; k < total; ++k) {
      q.ent[fill[q.i[k]]++] = static_cast<std::int32_t>(2 * k);
      q.ent[fill[q.j[k]]++] = static_cast<std::int32_t>(2 * k + 1);
    }
  }
  // pairs must be sorted by i (the build produces them so; checked here)
  for (std::size_t k = 1; k < total; ++k)
    if (q.i[k] < q.i[k - 1]) throw std::logic_error("pair list not sorted by i");
  // hot index of the force pass: pairs of particle i are [ioff[i], ioff[i+1]), j and shift packed
  q.ioff.assign(n + 1, 0);
  for (std::size_t k = 0; k < total; ++k) ++q.ioff[q.i[k] + 1];
  for (std::size_t k = 0; k < n; ++k) q.ioff[k + 1] += q.ioff[k];
  q.js.resize(total);
  for (std::size_t k = 0; k < total; ++k) {
    q.js[k].j = q.j[k];
    q.js[k].sx = static_cast<std::int8_t>(q.shift[0][k]);
    q.js[k].sy = static_cast<std::int8_t>(q.shift[1][k]);
    q.js[k].sz = static_cast<std::int8_t>(q.shift[2][k]);
    q.js[k].pad = 0;
    if (static_cast<double>(q.js[k].sx) != q.shift[0][k] || static_cast<double>(q.js[k].sy) != q.shift[1][k] ||
        static_cast<double>(q.js[k].sz) != q.shift[2][k])
      throw std::logic_error("pair image shift not a small integer");
  }
  q.pchunk.assign(kPartChunks + 1, 0);
  {
    std::size_t k = 0;
    for (int c = 0; c <= kPartChunks; ++c) {
      const std::size_t a = n * c / kPartChunks;
      while (k < total && static_cast<std::size_t>(q.i[k]) < a) ++k;
      q.pchunk[c] = static_cast<std::int32_t>(c == kPartChunks ? total : k);
    }
  }
  auto chunk_end = [&](std::size_t i) {
    // end of the particle chunk holding i
    std::size_t c = i * kPartChunks / std::max<std::size_t>(n, 1);
    while (c + 1 < static_cast<std::size_t>(kPartChunks) && n * (c + 1) / kPartChunks <= i) ++c;
    while (c > 0 && n * c / kPartChunks > i) --c;
    return n * (c + 1) / kPartChunks;
  };
  q.boff.assign(n + 1, 0);
  std::vector<std::uint8_t> isb(total, 0);
  for (std::size_t k = 0; k < total; ++k)
    if (static_cast<std::size_t>(q.j[k]) >= chunk_end(static_cast<std::size_t>(q.i[k]))) { isb[k] = 1; ++q.boff[q.j[k] + 1]; }
  for (std::size_t k = 0; k < n; ++k) q.boff[k + 1] += q.boff[k];
  q.bent.resize(q.boff[n]);
  {
    std::vector<std::int32_t> fill(q.boff.begin(), q.boff.end() - 1);
    for (std::size_t k = 0; k < total; ++k)
      if (isb[k]) q.bent[fill[q.j[k]]++] = static_cast<std::int32_t>(k);
  }
  q.bpos.assign(total, -1);
  for (std::size_t e = 0; e < q.bent.size(); ++e) q.bpos[static_cast<std::size_t>(q.bent[e])] = static_cast<std::int32_t>(e);
  q.bout.assign(q.bent.size(), Pairs::BOut{});
}

// ---- touching pairs in blocks (force_kernel) ----------------------------------------------
// The pair pass classifies each pair (touching or not) in scalar code and appends the touching
// ones (and, wet, the bridges at a gap) to a small structure-of-arrays block; the contact law
// then runs over the whole block as one branch-free loop (SIMD lanes), and a last scalar loop
// adds the forces to the spheres in pair order. Every pair sees exactly the operations of the
// former one-pair-at-a-time loop in the same order (no FMA contraction in any variant), so the
// result is bitwise the same whichever variant runs (AVX2, SSE4.2 or the baseline: simd_level).
namespace {
constexpr int kBlock = 64;
struct alignas(64) Block {
  // inputs (gathered by the pair pass)
  alignas(64) double lx[kBlock], ly[kBlock], lz[kBlock], d2[kBlock], rs[kBlock];
  alignas(64) double dvx[kBlock], dvy[kBlock], dvz[kBlock];   // v_j - v_i
  alignas(64) double swx[kBlock], swy[kBlock], swz[kBlock];   // w_i + w_j
  alignas(64) double ox[kBlock], oy[kBlock], oz[kBlock];      // r_i w_i + r_j w_j
  alignas(64) double kn[kBlock], fcap[kBlock];
  alignas(64) double Fx[kBlock], Fy[kBlock], Fz[kBlock];      // shear force in (0 if new), out
  alignas(64) double npx[kBlock], npy[kBlock], npz[kBlock];   // previous normal in, normal out
  // outputs
  alignas(64) double fn[kBlock], fx[kBlock], fy[kBlock], fz[kBlock];
  alignas(64) double cx[kBlock], cy[kBlock], cz[kBlock], h[kBlock];
  alignas(64) double gx[kBlock], gy[kBlock], gz[kBlock];      // wet: force on j of a bridge at a gap
  // per slot: pair, i, j; kind 0 contact, 1 bridge at a gap (wet, force in fx..fz by the pair pass)
  alignas(64) double ri[kBlock], rj[kBlock];
  std::int32_t k[kBlock], i[kBlock], j[kBlock];
  std::uint8_t kind[kBlock], was[kBlock];  // was: in contact in the previous pass
};
struct BlockConsts {
  double dt, ratio, tan_phi;
  double l00, l01, l02, l10, l11, l12, l20, l21, l22;
};

template <class Model, bool Diag>
inline __attribute__((always_inline)) void block_body(Block& b, int cnt, const BlockConsts& c) {
  const double dtl = c.dt;
  CoulombTangential tang;
  tang.ratio = c.ratio; tang.tan_phi = c.tan_phi;
  // the constants as locals (they cannot alias the block's arrays)
  const double l00 = c.l00, l01 = c.l01, l02 = c.l02, l10 = c.l10, l11 = c.l11, l12 = c.l12, l20 = c.l20,
               l21 = c.l21, l22 = c.l22;
#pragma omp simd
  for (int m = 0; m < cnt; ++m) {
    const double lx = b.lx[m], ly = b.ly[m], lz = b.lz[m], rs = b.rs[m];
    const double d = std::sqrt(b.d2[m]), inv = 1.0 / d;
    const double nx = lx * inv, ny = ly * inv, nz = lz * inv;
    double Fx = b.Fx[m], Fy = b.Fy[m], Fz = b.Fz[m];
    {
      // rotate with the normal: F -= F x (n_prev x n) (F = +0 for a new contact stays +0)
      const double px = b.npx[m], py = b.npy[m], pz = b.npz[m];
      const double ax = py * nz - pz * ny, ay = pz * nx - px * nz, az = px * ny - py * nx;
      double gx = Fy * az - Fz * ay, gy = Fz * ax - Fx * az, gz = Fx * ay - Fy * ax;
      Fx -= gx; Fy -= gy; Fz -= gz;
      // twist: F -= F x (0.5 dt n.(w_i + w_j) n)
      const double ang = 0.5 * dtl * (nx * b.swx[m] + ny * b.swy[m] + nz * b.swz[m]);
      const double tx = ang * nx, ty = ang * ny, tz = ang * nz;
      gx = Fy * tz - Fz * ty; gy = Fz * tx - Fx * tz; gz = Fx * ty - Fy * tx;
      Fx -= gx; Fy -= gy; Fz -= gz;
    }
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
    const double kn = b.kn[m];
    const double fnm = Model::normal_type::force(kn, rs - d);
    tang.update(kn, vrx - vn * nx, vry - vn * ny, vrz - vn * nz, dtl, fnm, Fx, Fy, Fz);
    b.Fx[m] = Fx; b.Fy[m] = Fy; b.Fz[m] = Fz;
    const double fcap = b.fcap[m];  // 0 when dry (x - 0.0 == x)
    b.fn[m] = fnm;
    b.fx[m] = (fnm - fcap) * nx + Fx; b.fy[m] = (fnm - fcap) * ny + Fy; b.fz[m] = (fnm - fcap) * nz + Fz;
    b.cx[m] = ny * Fz - nz * Fy; b.cy[m] = nz * Fx - nx * Fz; b.cz[m] = nx * Fy - ny * Fx;
    b.h[m] = 0.5 * (rs - d);
  }
}

// Three variants of the same source, chosen at run time (simd_level): the x86-64 baseline (SSE2),
// SSE4.2 (x86-64-v2: GCC vectorises the bit-blend select() only with SSE4.2's 64-bit compare, so
// the SSE2 variant runs the block as a scalar loop) and AVX2. None has FMA: the same IEEE
// operations in every variant, so the results are bitwise the same.
template <class Model, bool Diag>
void block_default(Block& b, int cnt, const BlockConsts& c) {
  block_body<Model, Diag>(b, cnt, c);
}
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
template <class Model, bool Diag>
__attribute__((target("sse4.2,popcnt"))) void block_sse42(Block& b, int cnt, const BlockConsts& c) {
  block_body<Model, Diag>(b, cnt, c);
}
template <class Model, bool Diag>
__attribute__((target("avx2"))) void block_avx2(Block& b, int cnt, const BlockConsts& c) {
  block_body<Model, Diag>(b, cnt, c);
}
// 0 baseline, 1 SSE4.2, 2 AVX2: the best the CPU has, capped by MUNSAT_SIMD=sse2|sse4.2|avx2
// (tests, A/B comparisons; MUNSAT_NO_AVX2=1, the older switch, caps at SSE4.2)
inline int simd_level() {
  static const int level = [] {
    __builtin_cpu_init();
    int l = __builtin_cpu_supports("avx2") ? 2 : (__builtin_cpu_supports("sse4.2") && __builtin_cpu_supports("popcnt")) ? 1 : 0;
    const char* no_avx2 = std::getenv("MUNSAT_NO_AVX2");
    if (no_avx2 && *no_avx2 && *no_avx2 != '0') l = std::min(l, 1);
    if (const char* e = std::getenv("MUNSAT_SIMD")) {
      const std::string v(e);
      const int cap = v == "sse2" ? 0 : v == "sse4.2" ? 1 : v == "avx2" ? 2 : -1;
      if (cap < 0)
        throw std::runtime_error("MUNSAT_SIMD = '" + v + "': allowed sse2, sse4.2, avx2 (caps the SIMD variant)");
      l = std::min(l, cap);
    }
    return l;
  }();
  return level;
}
#else
template <class Model, bool Diag>
void block_sse42(Block& b, int cnt, const BlockConsts& c) { block_body<Model, Diag>(b, cnt, c); }
template <class Model, bool Diag>
void block_avx2(Block& b, int cnt, const BlockConsts& c) { block_body<Model, Diag>(b, cnt, c); }
inline int simd_level() { return 0; }
#endif

// The integrator over a tile of up to kTile spheres (structure of arrays in, the same per-sphere
// operations as before, so bitwise the same; vectorised, AVX2 without FMA where available).
constexpr int kTile = 64;
struct IntegConsts {
  double dtl, damp, hdt;
  double i00, i01, i02, i10, i11, i12, i20, i21, i22;
  double n00, n01, n02, n10, n11, n12, n20, n21, n22;
};
struct alignas(64) Tile {
  alignas(64) double f[3][kTile], t[3][kTile];
  alignas(64) double d2[kTile];
};
inline double sgn_(double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); }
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
      a *= 1.0 - damp * sgn_(f * (v + hdt * a));
      vv[d] = v + dtl * a;
      V[d][i] = vv[d];
      const double t = tl.t[d][i];
      double al = t * ii;
      const double w = W[d][i];
      al *= 1.0 - damp * sgn_(t * (w + hdt * al));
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
    // orientation (not used by the force law, kept for output/restart): first-order quaternion
    // update q += dt/2 (0, w) q, renormalised by one Newton step of 1/sqrt (|q| stays 1 to O(dt^4 w^4))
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
#define MUNSAT_TILE_ARGS Tile& tl, int cnt, const IntegConsts& c, double* v0, double* v1, double* v2, \
    double* w0, double* w1, double* w2, double* s0p, double* s1p, double* s2p, const double* r0, \
    const double* r1, const double* r2, double* q0, double* q1, double* q2, double* q3, const double* IM, \
    const double* II
#define MUNSAT_TILE_CALL tl, cnt, c, v0, v1, v2, w0, w1, w2, s0p, s1p, s2p, r0, r1, r2, q0, q1, q2, q3, IM, II
void tile_default(MUNSAT_TILE_ARGS) { tile_body(MUNSAT_TILE_CALL); }
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
__attribute__((target("sse4.2,popcnt"))) void tile_sse42(MUNSAT_TILE_ARGS) { tile_body(MUNSAT_TILE_CALL); }
__attribute__((target("avx2"))) void tile_avx2(MUNSAT_TILE_ARGS) { tile_body(MUNSAT_TILE_CALL); }
#else
void tile_sse42(MUNSAT_TILE_ARGS) { tile_body(MUNSAT_TILE_CALL); }
void tile_avx2(MUNSAT_TILE_ARGS) { tile_body(MUNSAT_TILE_CALL); }
#endif
using TileFn = void (*)(MUNSAT_TILE_ARGS);
#undef MUNSAT_TILE_ARGS
#undef MUNSAT_TILE_CALL
}  // namespace

template <class Model, bool Stress, bool Diag>
void Engine::force_kernel(const Model& mdl) {
  const std::size_t n = p.size();
  const double h00 = H(0, 0), h01 = H(0, 1), h02 = H(0, 2), h10 = H(1, 0), h11 = H(1, 1),
               h12 = H(1, 2), h20 = H(2, 0), h21 = H(2, 1), h22 = H(2, 2);
  const double l00 = L(0, 0), l01 = L(0, 1), l02 = L(0, 2), l10 = L(1, 0), l11 = L(1, 1),
               l12 = L(1, 2), l20 = L(2, 0), l21 = L(2, 1), l22 = L(2, 2);
  const double dtl = dt;
  kpos_.resize(n);
  kvel_.resize(n);
  ft_.resize(n);
  if (pairs.ioff.size() != n + 1 || pairs.js.size() != pairs.size()) index_pairs();
  const std::int32_t* __restrict IOFF = pairs.ioff.data();
  const Pairs::JS* __restrict JSA = pairs.js.data();
  const double* __restrict KN = pairs.kn.data();
  double* __restrict fsx = pairs.fs[0].data(); double* __restrict fsy = pairs.fs[1].data();
  double* __restrict fsz = pairs.fs[2].data();
  double* __restrict npx = pairs.nprev[0].data(); double* __restrict npy = pairs.nprev[1].data();
  double* __restrict npz = pairs.nprev[2].data();
  std::uint8_t* __restrict touch = pairs.touching.data();
  std::uint8_t* __restrict bridge = pairs.bridge.data();
  double* __restrict FC0 = pairs.fcap0.data();  // wet only (empty when dry)
  BridgeHot* __restrict HOT = pairs.hot.data();   // wet only
  Pairs::Out* __restrict OUT = pairs.out.data();
  const std::int32_t* __restrict BOFF = pairs.boff.data();
  const std::int32_t* __restrict BPOS = pairs.bpos.data();
  Pairs::BOut* __restrict BOUT = pairs.bout.data();
  KPos* __restrict KP = kpos_.data();
  KVel* __restrict KV = kvel_.data();
  FT* __restrict FTA = ft_.data();
  std::array<std::array<double, 34>, kPartChunks> acc_all{};
  std::array<double, kPartChunks> unb{};
  const auto& tang = mdl.tangential;
  const bool want = want_sums_;

  const BlockConsts bc{dtl, tang.ratio, tang.tan_phi, l00, l01, l02, l10, l11, l12, l20, l21, l22};
  const int simd = simd_level();
  const bool pack = !kin_valid_;
  const auto weights = chunk_weights();
#pragma omp parallel if (n > 1000)
  {
    const ChunkRange mine = split_chunks<kPartChunks>(weights, omp_get_num_threads(), omp_get_thread_num());
    // packed kinematics snapshot (integrate() writes it; needed after a build, a restore or a
    // direct change of the state)
    if (pack) {
#pragma omp for schedule(static)
      for (std::size_t k = 0; k < n; ++k) {
        KP[k] = {p.s[0][k], p.s[1][k], p.s[2][k], p.r[k]};
        KV[k] = {p.v[0][k], p.v[1][k], p.v[2][k], 0.0, p.w[0][k], p.w[1][k], p.w[2][k], 0.0};
      }
    }
    // pair forces, chunk by chunk: own pairs summed directly, boundary pairs stored. The pairs
    // of a chunk go through a Block (see block_body): classified and gathered here, the contact
    // law over the block, then the block's forces into the spheres in pair order.
    Block blk;  // per thread
    for (int qc = 0; qc < mine.count; ++qc) {
      const int ch = (mine.first + qc) % kPartChunks;
      const std::size_t a0 = n * ch / kPartChunks, a1 = n * (ch + 1) / kPartChunks;
      for (std::size_t k = a0; k < a1; ++k) FTA[k] = FT{0, 0, 0, 0, 0, 0, 0, 0};
      double acc[34] = {0};  // [0..23] contacts, [24..32] sigma_cap (Eq. 5), [33] bridges
      const std::size_t jend = a1;
      int cnt = 0;
      const auto flush = [&]() {
        // wet: the slots of the bridges at a gap, listed without a data-dependent branch (about
        // one kept slot in ten, at random: a test per slot was a mispredicted branch)
        [[maybe_unused]] std::uint8_t gap_slot[kBlock];
        [[maybe_unused]] int n_gap_slots = 0;
        if constexpr (Model::capillary_type::active) {  // bridges at a gap: their curve segment
          for (int m = 0; m < cnt; ++m) {
            gap_slot[n_gap_slots] = static_cast<std::uint8_t>(m);
            n_gap_slots += static_cast<int>(blk.kind[m] != 0);
          }
          for (int q = 0; q < n_gap_slots; ++q) {
            const BridgeHot& hk = HOT[blk.k[gap_slot[q]]];
            __builtin_prefetch(hk.seg + hk.hint);
          }
        }
        // the kinematics and history of the kept pairs (gathered for contacts only)
        for (int m = 0; m < cnt; ++m) {
          const std::size_t k = static_cast<std::size_t>(blk.k[m]);
          const KVel& Vi = KV[blk.i[m]];
          const KVel& Vj = KV[blk.j[m]];
          const double ri = blk.ri[m], rj = blk.rj[m];
          blk.dvx[m] = Vj.vx - Vi.vx; blk.dvy[m] = Vj.vy - Vi.vy; blk.dvz[m] = Vj.vz - Vi.vz;
          blk.swx[m] = Vi.wx + Vj.wx; blk.swy[m] = Vi.wy + Vj.wy; blk.swz[m] = Vi.wz + Vj.wz;
          blk.ox[m] = ri * Vi.wx + rj * Vj.wx; blk.oy[m] = ri * Vi.wy + rj * Vj.wy; blk.oz[m] = ri * Vi.wz + rj * Vj.wz;
          blk.kn[m] = KN[k];
          // shear history; a new contact has none (the rotation of +0 is +0)
          const bool was = blk.was[m] != 0;
          blk.Fx[m] = select(was, fsx[k], 0.0); blk.Fy[m] = select(was, fsy[k], 0.0); blk.Fz[m] = select(was, fsz[k], 0.0);
          blk.npx[m] = npx[k]; blk.npy[m] = npy[k]; blk.npz[m] = npz[k];
          if constexpr (Model::capillary_type::active) blk.fcap[m] = FC0[k];  // the bridge at contact (cached at formation)
          else blk.fcap[m] = 0.0;
        }
        if (simd == 2) block_avx2<Model, Diag>(blk, cnt, bc);
        else if (simd == 1) block_sse42<Model, Diag>(blk, cnt, bc);
        else block_default<Model, Diag>(blk, cnt, bc);
        if constexpr (Model::capillary_type::active) {
          // bridges at a gap: central attractive force until the gap reaches d_rupt (kind 2: ruptured)
          for (int q = 0; q < n_gap_slots; ++q) {
            const int m = gap_slot[q];
            const std::size_t k = static_cast<std::size_t>(blk.k[m]);
            const double d = std::sqrt(blk.d2[m]), rs = blk.rs[m];
            BridgeHot& hk = HOT[k];
            if (hk.ruptured(d - rs)) {
              pairs.clear_bridge(k);
              OUT[k] = Pairs::Out{};
              blk.kind[m] = 2;
            } else {
              const double fc = hk.force(d - rs), inv = 1.0 / d;
              const double lx = blk.lx[m], ly = blk.ly[m], lz = blk.lz[m];
              blk.gx[m] = -fc * lx * inv; blk.gy[m] = -fc * ly * inv; blk.gz[m] = -fc * lz * inv;  // on j, towards i
            }
          }
        }
        for (int m = 0; m < cnt; ++m) {
          const std::size_t k = static_cast<std::size_t>(blk.k[m]);
          const int i = blk.i[m], j = blk.j[m];
          const bool boundary = static_cast<std::size_t>(j) >= jend;
          FT& A = FTA[i];
          const double lx = blk.lx[m], ly = blk.ly[m], lz = blk.lz[m];
          if constexpr (Model::capillary_type::active) {
            if (blk.kind[m] == 2) continue;  // ruptured in this pass
            if (blk.kind[m]) {  // a bridge at a gap: its central force
              const double fx = blk.gx[m], fy = blk.gy[m], fz = blk.gz[m];
              A.fx -= fx; A.fy -= fy; A.fz -= fz;
              if (!boundary) {
                FT& B = FTA[j];
                B.fx += fx; B.fy += fy; B.fz += fz;
              } else {
                Pairs::Out o;
                o.fx = fx; o.fy = fy; o.fz = fz;
                OUT[k] = o;
                Pairs::BOut bo;
                bo.fx = fx; bo.fy = fy; bo.fz = fz;
                BOUT[BPOS[k]] = bo;
              }
              if constexpr (Stress) {
                const double fl[3] = {fx, fy, fz}, ll[3] = {lx, ly, lz};
                for (int a = 0; a < 3; ++a)
                  for (int b = 0; b < 3; ++b) acc[24 + 3 * a + b] += fl[a] * ll[b];
                acc[33] += 1.0;
              }
              continue;
            }
          }
          const double fx = blk.fx[m], fy = blk.fy[m], fz = blk.fz[m];
          const double cx = blk.cx[m], cy = blk.cy[m], cz = blk.cz[m], h = blk.h[m], fnm = blk.fn[m];
          const double Fx = blk.Fx[m], Fy = blk.Fy[m], Fz = blk.Fz[m];
          const double nx = blk.npx[m], ny = blk.npy[m], nz = blk.npz[m];
          fsx[k] = Fx; fsy[k] = Fy; fsz[k] = Fz;
          npx[k] = nx; npy[k] = ny; npz[k] = nz;
          const double ai = blk.ri[m] - h;
          A.fx -= fx; A.fy -= fy; A.fz -= fz;
          A.tx -= ai * cx; A.ty -= ai * cy; A.tz -= ai * cz;
          if (!boundary) {
            FT& B = FTA[j];
            const double aj = blk.rj[m] - h;
            B.fx += fx; B.fy += fy; B.fz += fz;
            B.tx -= aj * cx; B.ty -= aj * cy; B.tz -= aj * cz;
          } else {
            const double aj = blk.rj[m] - h;
            BOUT[BPOS[k]] = Pairs::BOut{fx, fy, fz, aj * cx, aj * cy, aj * cz};
          }
          if (Stress) {  // (Pairs::out is read only after a pass with the sums: output, VTK)
            Pairs::Out o;
            o.fx = fx; o.fy = fy; o.fz = fz; o.cx = cx; o.cy = cy; o.cz = cz; o.h = h; o.fn = fnm;
            OUT[k] = o;
          }
          if constexpr (Stress) {
            const double fcap = blk.fcap[m];
            const double nl[3] = {fnm * nx, fnm * ny, fnm * nz};
            const double tl[3] = {Fx, Fy, Fz};
            const double ll[3] = {lx, ly, lz};
            for (int a = 0; a < 3; ++a)
              for (int b = 0; b < 3; ++b) { acc[3 * a + b] += nl[a] * ll[b]; acc[12 + 3 * a + b] += tl[a] * ll[b]; }
            acc[9] += KN[k] * lx * lx * nx * nx;
            acc[10] += KN[k] * ly * ly * ny * ny;
            acc[11] += KN[k] * lz * lz * nz * nz;
            acc[21] += std::sqrt((fx + fcap * nx) * (fx + fcap * nx) + (fy + fcap * ny) * (fy + fcap * ny) +
                                 (fz + fcap * nz) * (fz + fcap * nz));
            acc[22] += 1.0;
            if constexpr (Model::capillary_type::active) {
              if (bridge[k]) {
                const double fl[3] = {-fcap * nx, -fcap * ny, -fcap * nz};
                for (int a = 0; a < 3; ++a)
                  for (int b = 0; b < 3; ++b) acc[24 + 3 * a + b] += fl[a] * ll[b];
                acc[33] += 1.0;
              }
            }
          }
        }
        cnt = 0;
      };
      for (std::size_t i = a0; i < a1; ++i) {
      const KPos Pi = KP[i];
      const std::size_t kb = static_cast<std::size_t>(IOFF[i]), ke = static_cast<std::size_t>(IOFF[i + 1]);
      for (std::size_t k = kb; k < ke; ++k) {
        const Pairs::JS jk = JSA[k];
        const int j = jk.j;
        const KPos Pj = KP[j];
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
          if (!tnow) {
            fsx[k] = fsy[k] = fsz[k] = 0.0;
            OUT[k] = Pairs::Out{};
            if (BPOS[k] >= 0) BOUT[BPOS[k]] = Pairs::BOut{};
          }
        }
        if constexpr (Model::capillary_type::active) {
          // (the flags combined with bit operations: each branch below is rarely taken)
          // one small integer, so that no branch depends on the touching test alone (2 touching
          // without a bridge: form one; 1 a bridge at a gap; 0 and 3 need nothing here)
          const int code = 2 * static_cast<int>(tnow) + static_cast<int>(bridge[k] != 0);
          if (code == 2 && mdl.capillary.form_on_contact) {
            pairs.set_bridge(k, mdl.capillary.lookup->pair(ri, rj), mdl.capillary.lookup->scene().surface_tension);
          }
          if (code == 1) {
            // a bridge at a gap: evaluated at the block's flush (rupture test and force), by
            // which time its hot state, prefetched now, has arrived
            __builtin_prefetch(&HOT[k]);  // one cache line (BridgeHot is 64 bytes, aligned)
            blk.kind[m] = 1;
            if (++cnt == kBlock) flush();
            continue;
          }
        }
        cnt += static_cast<int>(tnow);
        if (cnt == kBlock) flush();
      }
      }
      flush();
      if constexpr (Stress)
        for (int a = 0; a < 34; ++a) acc_all[ch][a] = acc[a];
    }
    // boundary contributions in CSR order, then the SoA force / torque arrays (after every
    // chunk has stored its boundary pairs; the end of the parallel region is the next barrier)
    // (without sums integrate() does this while it reads the forces: ft_state_ 1)
    if (Stress) {
#pragma omp barrier
    for (int qc = 0; qc < mine.count; ++qc) {
      const int ch = (mine.first + qc) % kPartChunks;
      const std::size_t a0 = n * ch / kPartChunks, a1 = n * (ch + 1) / kPartChunks;
      double u = 0.0;
      for (std::size_t i = a0; i < a1; ++i) {
        FT A = FTA[i];
        for (std::int32_t e = BOFF[i]; e < BOFF[i + 1]; ++e) {
          const Pairs::BOut& o = BOUT[e];
          A.fx += o.fx; A.fy += o.fy; A.fz += o.fz;
          A.tx -= o.tx; A.ty -= o.ty; A.tz -= o.tz;
        }
        FTA[i] = A;
        p.f[0][i] = A.fx; p.f[1][i] = A.fy; p.f[2][i] = A.fz;
        p.t[0][i] = A.tx; p.t[1][i] = A.ty; p.t[2][i] = A.tz;
        if (want) u += std::sqrt(A.fx * A.fx + A.fy * A.fy + A.fz * A.fz);
      }
      unb[ch] = u;
    }
    }
  }
  ft_state_ = Stress ? 2 : 1;
  if constexpr (Stress) {
    Sums s;
    const double iv = 1.0 / volume();
    for (int ch = 0; ch < kPartChunks; ++ch) {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          s.sigma_n(a, b) += acc_all[ch][3 * a + b];
          s.sigma_t(a, b) += acc_all[ch][12 + 3 * a + b];
        }
      for (int a = 0; a < 3; ++a) s.stiff[a] += acc_all[ch][9 + a];
      s.sum_fc += acc_all[ch][21];
      s.n_contacts += static_cast<std::int64_t>(acc_all[ch][22]);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) s.sigma_cap(a, b) += acc_all[ch][24 + 3 * a + b];
      s.n_bridges += static_cast<std::int64_t>(acc_all[ch][33]);
    }
    s.sigma_n *= iv; s.sigma_t *= iv; s.stiff *= iv; s.sigma_cap *= iv;
    s.sigma = s.sigma_n + s.sigma_t;
    sums = s;
  }
  if (want) {
    double sf = 0.0;
    for (double a : unb) sf += a;
    const double mean_f = n ? sf / static_cast<double>(n) : 0.0;
    const double mean_c = sums.n_contacts ? sums.sum_fc / static_cast<double>(sums.n_contacts) : 0.0;
    unbalanced = mean_c > 0.0 ? mean_f / mean_c : (mean_f > 0.0 ? 1e300 : 0.0);
  }
}

const char* Engine::simd_variant() {
  switch (simd_level()) {
    case 2: return "AVX2";
    case 1: return "SSE4.2";
    default: return "baseline (SSE2 on x86-64)";
  }
}

std::array<std::int64_t, kPartChunks> Engine::chunk_weights() const {
  std::array<std::int64_t, kPartChunks> w;
  w.fill(1);  // no pair index yet: equal chunks
  if (pairs.pchunk.size() == static_cast<std::size_t>(kPartChunks) + 1)
    for (int c = 0; c < kPartChunks; ++c) w[c] = pairs.pchunk[c + 1] - pairs.pchunk[c];
  return w;
}

void Engine::compute_forces() {
  if (dt <= 0.0) update_dt();
  if (list_invalid()) build_list();
  // orthogonal cell and diagonal velocity gradient: the kernel skips the zero products
  const bool diag = H(0, 1) == 0.0 && H(0, 2) == 0.0 && H(1, 0) == 0.0 && H(1, 2) == 0.0 && H(2, 0) == 0.0 &&
                    H(2, 1) == 0.0 && L(0, 1) == 0.0 && L(0, 2) == 0.0 && L(1, 0) == 0.0 && L(1, 2) == 0.0 &&
                    L(2, 0) == 0.0 && L(2, 1) == 0.0;
  // One instantiation per (model, sums wanted, diagonal cell): chosen once per force pass.
  const auto run_kernel = [&](auto& m) {
    using M = std::remove_reference_t<decltype(m)>;
    if (diag) {
      if (want_sums_) force_kernel<M, true, true>(m);
      else force_kernel<M, false, true>(m);
    } else {
      if (want_sums_) force_kernel<M, true, false>(m);
      else force_kernel<M, false, false>(m);
    }
  };
  if (wet) {
    wet_model.normal = model.normal;
    wet_model.tangential = model.tangential;
    if (pairs.pb.size() != pairs.size() || pairs.hot.size() != pairs.size() || pairs.fcap0.size() != pairs.size())
      throw std::logic_error("wet pair state not sized (WetCoupling::attach)");
    run_kernel(wet_model);
    return;
  }
  run_kernel(model);
}

void Engine::integrate() {
  const std::size_t n = p.size();
  const Mat3 Hn = (Mat3::Identity() + L * dt) * H;
  const Mat3 Hi = Hn.inverse();
  const double i00 = Hi(0, 0) * dt, i01 = Hi(0, 1) * dt, i02 = Hi(0, 2) * dt, i10 = Hi(1, 0) * dt,
               i11 = Hi(1, 1) * dt, i12 = Hi(1, 2) * dt, i20 = Hi(2, 0) * dt, i21 = Hi(2, 1) * dt,
               i22 = Hi(2, 2) * dt;
  const double n00 = Hn(0, 0), n01 = Hn(0, 1), n02 = Hn(0, 2), n10 = Hn(1, 0), n11 = Hn(1, 1), n12 = Hn(1, 2),
               n20 = Hn(2, 0), n21 = Hn(2, 1), n22 = Hn(2, 2);
  const double dtl = dt, damp = par.damping, hdt = 0.5 * dt;
  double* __restrict V[3] = {p.v[0].data(), p.v[1].data(), p.v[2].data()};
  double* __restrict W[3] = {p.w[0].data(), p.w[1].data(), p.w[2].data()};
  double* __restrict S[3] = {p.s[0].data(), p.s[1].data(), p.s[2].data()};
  const double* __restrict F[3] = {p.f[0].data(), p.f[1].data(), p.f[2].data()};
  const double* __restrict T[3] = {p.t[0].data(), p.t[1].data(), p.t[2].data()};
  const double* __restrict R[3] = {p.sref[0].data(), p.sref[1].data(), p.sref[2].data()};
  double* __restrict Q[4] = {p.q[0].data(), p.q[1].data(), p.q[2].data(), p.q[3].data()};
  const double* __restrict IM = p.inv_m.data();
  const double* __restrict II = p.inv_I.data();
  const double* __restrict RR = p.r.data();
  kpos_.resize(n);
  kvel_.resize(n);
  KPos* __restrict KP = kpos_.data();
  KVel* __restrict KV = kvel_.data();
  // the forces: from the force pass's per-sphere records (adding the boundary pairs, in their CSR
  // order, when the pass left that to us), or from p.f / p.t
  const int fst = ft_.size() == n ? ft_state_ : 0;
  const FT* __restrict FTA = ft_.data();
  const std::int32_t* __restrict BOFF = pairs.boff.data();
  const Pairs::BOut* __restrict BOUT = pairs.bout.data();
  const IntegConsts ic{dtl, damp, hdt, i00, i01, i02, i10, i11, i12, i20, i21, i22,
                       n00, n01, n02, n10, n11, n12, n20, n21, n22};
  const int simd = simd_level();
  const TileFn tile = simd == 2 ? tile_avx2 : simd == 1 ? tile_sse42 : tile_default;
  // the same chunks per thread as the force pass (split_chunks): each thread moves the spheres
  // whose forces it summed, and its caches keep them for the next force pass
  const auto weights = chunk_weights();
  double maxd2 = 0.0;
  constexpr double kHuge = std::numeric_limits<double>::infinity();
#pragma omp parallel if (n > 1000) reduction(max : maxd2)
  {
    Tile tl;  // per thread
    const ChunkRange mine = split_chunks<kPartChunks>(weights, omp_get_num_threads(), omp_get_thread_num());
    for (int qc = 0; qc < mine.count; ++qc) {
    const int ch = (mine.first + qc) % kPartChunks;
    const std::size_t a0 = n * ch / kPartChunks, a1 = n * (ch + 1) / kPartChunks;
    for (std::size_t i0 = a0; i0 < a1; i0 += kTile) {
      const std::size_t i1 = std::min(a1, i0 + kTile);
      const int cnt = static_cast<int>(i1 - i0);
      for (std::size_t i = i0; i < i1; ++i) {
        const std::size_t m = i - i0;
        if (fst == 0) {
          for (int d = 0; d < 3; ++d) { tl.f[d][m] = F[d][i]; tl.t[d][m] = T[d][i]; }
        } else {
          FT A = FTA[i];
          if (fst == 1)
            for (std::int32_t e = BOFF[i]; e < BOFF[i + 1]; ++e) {
              const Pairs::BOut& o = BOUT[e];
              A.fx += o.fx; A.fy += o.fy; A.fz += o.fz;
              A.tx -= o.tx; A.ty -= o.ty; A.tz -= o.tz;
            }
          tl.f[0][m] = A.fx; tl.f[1][m] = A.fy; tl.f[2][m] = A.fz;
          tl.t[0][m] = A.tx; tl.t[1][m] = A.ty; tl.t[2][m] = A.tz;
        }
      }
      tile(tl, cnt, ic, V[0] + i0, V[1] + i0, V[2] + i0, W[0] + i0, W[1] + i0,
                                            W[2] + i0, S[0] + i0, S[1] + i0, S[2] + i0, R[0] + i0, R[1] + i0,
                                            R[2] + i0, Q[0] + i0, Q[1] + i0, Q[2] + i0, Q[3] + i0, IM + i0, II + i0);
      for (std::size_t i = i0; i < i1; ++i) {
        const std::size_t m = i - i0;
        KP[i] = {S[0][i], S[1][i], S[2][i], RR[i]};
        KV[i] = {V[0][i], V[1][i], V[2][i], 0.0, W[0][i], W[1][i], W[2][i], 0.0};
#ifndef MUNSAT_NO_HEALTH_CHECK
        maxd2 = std::max(maxd2, tl.d2[m] <= kHuge ? tl.d2[m] : kHuge);  // NaN counts as huge: the health check sees it
#else
        maxd2 = std::max(maxd2, tl.d2[m]);
#endif
      }
    }
    }
  }
  H = Hn;
  kin_valid_ = true;
  max_disp = std::sqrt(maxd2);
  time += dt;
  ++step;
}

double Engine::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    double v2 = 0, w2 = 0;
    for (int d = 0; d < 3; ++d) { v2 += p.v[d][i] * p.v[d][i]; w2 += p.w[d][i] * p.w[d][i]; }
    e += 0.5 * p.m[i] * v2 + 0.5 * w2 / p.inv_I[i];
  }
  return e;
}

double Engine::porosity() const {
  double vs = 0.0;
  for (double r : p.r) vs += 4.0 / 3.0 * kPi * r * r * r;
  return 1.0 - vs / volume();
}

void Engine::coordination(double& z, double& z_mech, std::int64_t& n_contacts,
                          std::int64_t& n_rattlers) const {
  const std::size_t n = p.size();
  std::vector<int> cnt(n, 0);
  n_contacts = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (pairs.touching[k]) { ++cnt[pairs.i[k]]; ++cnt[pairs.j[k]]; ++n_contacts; }
  z = n ? 2.0 * static_cast<double>(n_contacts) / static_cast<double>(n) : 0.0;
  // remove rattlers (< 2 contacts) iteratively
  std::vector<char> gone(n, 0);
  bool changed = true;
  std::int64_t nc = n_contacts;
  while (changed) {
    changed = false;
    for (std::size_t i = 0; i < n; ++i)
      if (!gone[i] && cnt[i] < 2) {
        gone[i] = 1; changed = true;
        for (std::int32_t e = pairs.off[i]; e < pairs.off[i + 1]; ++e) {
          const std::int32_t k = pairs.ent[e] >> 1;
          if (!pairs.touching[k]) continue;
          const std::int32_t o = (pairs.ent[e] & 1) ? pairs.i[k] : pairs.j[k];
          if (!gone[o]) { --cnt[o]; --cnt[i]; --nc; }
        }
      }
  }
  n_rattlers = std::count(gone.begin(), gone.end(), 1);
  const std::int64_t nm = static_cast<std::int64_t>(n) - n_rattlers;
  z_mech = nm > 0 ? 2.0 * static_cast<double>(nc) / static_cast<double>(nm) : 0.0;
}

}  // namespace munsat::runtime
