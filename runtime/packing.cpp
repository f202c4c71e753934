#include "runtime/packing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace munsat::runtime {

namespace {

// Periodic bins of a cubic cell of edge L, at least `cut` wide; fewer than 3 per axis: none (the
// callers then test every pair).
struct FlatBins {
  int nb = 0;  // per axis; 0: no bins
  double L = 0.0;
  FlatBins(double L_, double cut) : L(L_) {
    const double n = std::floor(L / cut);
    nb = n >= 3.0 ? static_cast<int>(std::min(n, 1024.0)) : 0;
  }
  int axis(double x) const { return std::min(nb - 1, std::max(0, static_cast<int>(x / L * nb))); }
  std::size_t index(int a, int b, int c) const { return (static_cast<std::size_t>(a) * nb + b) * nb + c; }
  std::size_t index(const Vec3& x) const { return index(axis(x[0]), axis(x[1]), axis(x[2])); }
  std::size_t count() const { return static_cast<std::size_t>(nb) * nb * nb; }
};

}  // namespace

bool insert_random(const std::vector<double>& r, double Lc, std::mt19937_64& rng, int max_attempts,
                   std::vector<Vec3>& xs, const std::function<void(std::size_t)>& tick) {
  const std::size_t n = r.size();
  const double rmax = n ? *std::max_element(r.begin(), r.end()) : 0.0;
  // bins of width >= 2 r_max (every overlapping partner is in the 27 bins around a centre), or
  // one bin holding every sphere
  const int nb = std::max(1, static_cast<int>(std::floor(Lc / (2.0 * rmax))));
  std::vector<std::int32_t> head(static_cast<std::size_t>(nb) * nb * nb, -1), next(n, -1);
  xs.clear();
  xs.reserve(n);
  auto bidx = [&](int a, int b, int c) { return (static_cast<std::size_t>(a) * nb + b) * nb + c; };
  const int lo = nb < 3 ? 0 : -1, hi = nb < 3 ? nb - 1 : 1;
  for (std::size_t k = 0; k < n; ++k) {
    if ((k & 0xffff) == 0) tick(k);
    bool placed = false;
    for (int attempt = 0; attempt < max_attempts && !placed; ++attempt) {
      Vec3 x(Lc * uniform01(rng), Lc * uniform01(rng), Lc * uniform01(rng));
      int b[3];
      for (int d = 0; d < 3; ++d) b[d] = std::min(nb - 1, static_cast<int>(x[d] / Lc * nb));
      bool ok = true;
      for (int dx = lo; dx <= hi && ok; ++dx)
        for (int dy = lo; dy <= hi && ok; ++dy)
          for (int dz = lo; dz <= hi && ok; ++dz) {
            const int cx = nb < 3 ? dx : (b[0] + dx + nb) % nb, cy = nb < 3 ? dy : (b[1] + dy + nb) % nb,
                      cz = nb < 3 ? dz : (b[2] + dz + nb) % nb;
            for (std::int32_t o = head[bidx(cx, cy, cz)]; o >= 0; o = next[static_cast<std::size_t>(o)]) {
              Vec3 d = xs[static_cast<std::size_t>(o)] - x;
              for (int c = 0; c < 3; ++c) d[c] -= Lc * std::round(d[c] / Lc);
              const double rs = r[k] + r[static_cast<std::size_t>(o)];
              if (d.squaredNorm() < rs * rs) { ok = false; break; }
            }
          }
      if (ok) {
        const std::size_t bb = bidx(b[0], b[1], b[2]);
        next[k] = head[bb];
        head[bb] = static_cast<std::int32_t>(k);
        xs.push_back(x);
        placed = true;
      }
    }
    if (!placed) return false;
  }
  tick(n);
  return true;
}

namespace {

// Full neighbour lists (both directions) in CSR form: partners of i are nbr[off[i] .. off[i+1]),
// each with the image offset (in units of L) of the partner.
struct Neighbours {
  std::vector<std::int64_t> off;
  std::vector<std::int32_t> j;
  std::vector<std::array<std::int8_t, 3>> img;
};

void build_neighbours(const std::vector<Vec3>& x, const std::vector<double>& r, double L, double skin,
                      Neighbours& nl) {
  const std::size_t n = x.size();
  const double rmax = *std::max_element(r.begin(), r.end());
  const FlatBins bins(L, 2.0 * rmax + skin);
  // counting sort of the sphere indices by bin
  std::vector<std::int64_t> start;
  std::vector<std::int32_t> order(n);
  std::vector<std::size_t> bi(n, 0);
  if (bins.nb) {
    start.assign(bins.count() + 1, 0);
    for (std::size_t k = 0; k < n; ++k) { bi[k] = bins.index(x[k]); ++start[bi[k] + 1]; }
    for (std::size_t b = 0; b < bins.count(); ++b) start[b + 1] += start[b];
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) order[static_cast<std::size_t>(fill[bi[k]]++)] = static_cast<std::int32_t>(k);
  }
  constexpr int kBlocks = 64;  // fixed blocks of spheres: the lists do not depend on the thread count
  std::vector<std::vector<std::int32_t>> bj(kBlocks);
  std::vector<std::vector<std::array<std::int8_t, 3>>> bimg(kBlocks);
  std::vector<std::int64_t> cnt(n, 0);
  const int nb = bins.nb;
#pragma omp parallel for schedule(dynamic, 1) if (n > 4000)
  for (int blk = 0; blk < kBlocks; ++blk) {
    const std::size_t i0 = n * blk / kBlocks, i1 = n * (blk + 1) / kBlocks;
    auto& oj = bj[blk];
    auto& oi = bimg[blk];
    for (std::size_t i = i0; i < i1; ++i) {
      std::int64_t c = 0;
      auto test = [&](std::size_t jj, int sx, int sy, int sz) {
        if (jj == i) return;
        const Vec3 d(x[jj][0] + sx * L - x[i][0], x[jj][1] + sy * L - x[i][1], x[jj][2] + sz * L - x[i][2]);
        const double rc = r[i] + r[jj] + skin;
        if (d.squaredNorm() < rc * rc) {
          oj.push_back(static_cast<std::int32_t>(jj));
          oi.push_back({static_cast<std::int8_t>(sx), static_cast<std::int8_t>(sy), static_cast<std::int8_t>(sz)});
          ++c;
        }
      };
      if (!nb) {  // every partner at its nearest image
        for (std::size_t jj = 0; jj < n; ++jj) {
          int s[3];
          for (int d = 0; d < 3; ++d) s[d] = -static_cast<int>(std::lround((x[jj][d] - x[i][d]) / L));
          test(jj, s[0], s[1], s[2]);
        }
      } else {
        const int a0 = bins.axis(x[i][0]), a1 = bins.axis(x[i][1]), a2 = bins.axis(x[i][2]);
        for (int dx = -1; dx <= 1; ++dx) {
          int cx = a0 + dx, sx = 0;
          if (cx < 0) { cx += nb; sx = -1; } else if (cx >= nb) { cx -= nb; sx = 1; }
          for (int dy = -1; dy <= 1; ++dy) {
            int cy = a1 + dy, sy = 0;
            if (cy < 0) { cy += nb; sy = -1; } else if (cy >= nb) { cy -= nb; sy = 1; }
            for (int dz = -1; dz <= 1; ++dz) {
              int cz = a2 + dz, sz = 0;
              if (cz < 0) { cz += nb; sz = -1; } else if (cz >= nb) { cz -= nb; sz = 1; }
              const std::size_t b = bins.index(cx, cy, cz);
              for (std::int64_t e = start[b]; e < start[b + 1]; ++e)
                test(static_cast<std::size_t>(order[static_cast<std::size_t>(e)]), sx, sy, sz);
            }
          }
        }
      }
      cnt[i] = c;
    }
  }
  nl.off.assign(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k) nl.off[k + 1] = nl.off[k] + cnt[k];
  nl.j.resize(static_cast<std::size_t>(nl.off[n]));
  nl.img.resize(nl.j.size());
  std::size_t e = 0;
  for (int blk = 0; blk < kBlocks; ++blk) {
    std::copy(bj[blk].begin(), bj[blk].end(), nl.j.begin() + static_cast<std::ptrdiff_t>(e));
    std::copy(bimg[blk].begin(), bimg[blk].end(), nl.img.begin() + static_cast<std::ptrdiff_t>(e));
    e += bj[blk].size();
  }
}

// Every centre into [0, L)^3 (its periodic image).
void wrap_into_cell(std::vector<Vec3>& x, double L) {
  for (auto& p : x)
    for (int d = 0; d < 3; ++d) {
      p[d] -= L * std::floor(p[d] / L);
      if (p[d] >= L) p[d] = 0.0;
    }
}

}  // namespace

QuenchResult quench_packing(std::vector<double> r, double L, std::mt19937_64& rng, std::int64_t max_iterations,
                        const std::function<void(std::int64_t, double)>& tick) {
  const std::size_t n = r.size();
  QuenchResult res;
  std::vector<Vec3> x(n);
  for (auto& p : x) {
    const double a = uniform01(rng), b = uniform01(rng), c = uniform01(rng);
    p = Vec3(L * a, L * b, L * c);
  }
  // spatial order (the radii are independent of the centres, so they stay with their sphere)
  {
    const double rmax = *std::max_element(r.begin(), r.end());
    const FlatBins bins(L, 2.0 * rmax);
    if (bins.nb) {
      std::vector<std::size_t> key(n), perm(n);
      for (std::size_t k = 0; k < n; ++k) key[k] = bins.index(x[k]);
      std::iota(perm.begin(), perm.end(), std::size_t{0});
      std::stable_sort(perm.begin(), perm.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
      std::vector<Vec3> xs(n);
      std::vector<double> rs(n);
      for (std::size_t k = 0; k < n; ++k) { xs[k] = x[perm[k]]; rs[k] = r[perm[k]]; }
      x.swap(xs);
      r.swap(rs);
    }
  }
  std::vector<double> re(n);  // inflated radii
  for (std::size_t k = 0; k < n; ++k) re[k] = r[k] * (1.0 + kQuenchInflation);
  const double rmean = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(n);
  const double skin = 0.4 * rmean;
  Neighbours nl;
  std::vector<Vec3> xref, dx(n, Vec3::Zero());
  bool need_build = true;
  for (std::int64_t it = 0;; ++it) {
    if (need_build) {
      wrap_into_cell(x, L);
      build_neighbours(x, re, L, skin, nl);
      xref = x;
      need_build = false;
      ++res.builds;
    }
    // one steepest-descent step of E = 1/2 sum_pairs overlap^2 (each sphere of an overlapping
    // pair moves away by half the pair's overlap), from the positions at the start of the step
    // (Jacobi: every sphere's move is its own sum, in list order, for any thread count)
    double worst = -1e300;
#pragma omp parallel for schedule(static) reduction(max : worst) if (n > 4000)
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 m = Vec3::Zero();
      double w = -1e300;
      const Vec3 xi = x[i];
      for (std::int64_t e = nl.off[i]; e < nl.off[i + 1]; ++e) {
        const std::size_t j = static_cast<std::size_t>(nl.j[static_cast<std::size_t>(e)]);
        const auto& s = nl.img[static_cast<std::size_t>(e)];
        const Vec3 d(x[j][0] + s[0] * L - xi[0], x[j][1] + s[1] * L - xi[1], x[j][2] + s[2] * L - xi[2]);
        const double d2 = d.squaredNorm();
        const double sum = r[i] + r[j], contact = re[i] + re[j];
        if (d2 >= contact * contact) continue;  // no overlap: no move, and below the largest one
        const double dist = std::sqrt(d2);
        const double o = contact - dist;
        w = std::max(w, o / sum);
        // coincident centres: a fixed direction by index
        const Vec3 u = dist > 1e-12 * sum ? Vec3(d / dist) : Vec3(i < j ? 1.0 : -1.0, 0.0, 0.0);
        m -= 0.5 * o * u;
      }
      dx[i] = m;
      worst = std::max(worst, w);
    }
    res.iterations = it;
    res.max_overlap = worst > -1e300 ? worst - kQuenchInflation : -kQuenchInflation;
    const double c = std::max(worst, 0.0) / kQuenchInflation;
    if ((it & 15) == 0) tick(it, c);
    if (c < 1.0) { res.converged = true; break; }
    if (it >= max_iterations) break;
    double far = 0.0;
#pragma omp parallel for schedule(static) reduction(max : far) if (n > 4000)
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += dx[i];
      far = std::max(far, (x[i] - xref[i]).squaredNorm());
    }
    if (2.0 * std::sqrt(far) > skin) need_build = true;
  }
  tick(res.iterations, std::max(res.max_overlap + kQuenchInflation, 0.0) / kQuenchInflation);
  wrap_into_cell(x, L);
  res.x = std::move(x);
  res.r = std::move(r);
  return res;
}

}  // namespace munsat::runtime
