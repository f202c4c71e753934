#include "runtime/neighbour_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace munsat::runtime {

namespace {

// Bins of the cell list: counts per axis from the cell's face distances (width >= cut), or one
// bin (all-pairs search) when an axis has fewer than 3.
struct Bins {
  std::array<int, 3> nb{};
  bool brute = false;
  int of(const Particles& p, std::size_t k, int d) const {
    const int b = static_cast<int>(p.s[d][k] * nb[d]);
    return std::min(std::max(b, 0), nb[d] - 1);
  }
  std::size_t index(const Particles& p, std::size_t k) const {
    return (static_cast<std::size_t>(of(p, k, 0)) * nb[1] + of(p, k, 1)) * nb[2] + of(p, k, 2);
  }
  std::size_t count() const { return brute ? 1 : static_cast<std::size_t>(nb[0]) * nb[1] * nb[2]; }
};

Bins make_bins(const Mat3& H, double cut, std::size_t n) {
  Bins b;
  const double V = std::abs(H.determinant());
  for (int d = 0; d < 3; ++d) {
    const Vec3 a = H.col((d + 1) % 3), c = H.col((d + 2) % 3);
    const double width = V / a.cross(c).norm();
    double nbd = std::floor(width / cut);
    nbd = std::min(nbd, 1024.0);
    b.nb[d] = std::max(1, static_cast<int>(nbd));
    if (b.nb[d] < 3) b.brute = true;
  }
  while (!b.brute && static_cast<double>(b.nb[0]) * b.nb[1] * b.nb[2] > 8.0 * static_cast<double>(n) + 64.0) {
    const int d = static_cast<int>(std::max_element(b.nb.begin(), b.nb.end()) - b.nb.begin());
    b.nb[d] = std::max(3, b.nb[d] / 2 + 1);
    if (b.nb[0] == 3 && b.nb[1] == 3 && b.nb[2] == 3) break;
  }
  return b;
}

// Spatial sort (counting sort by bin): permutes every per-sphere array; returns inv[old] = new and
// fills start[b] (first sphere of bin b, new order).
std::vector<std::int32_t> sort_by_bin(Particles& p, const Bins& bins, std::vector<std::size_t>& start) {
  const std::size_t n = p.size();
  std::vector<std::int32_t> perm(n), inv(n);  // perm[new] = old
  start.assign(bins.count() + 1, 0);
  if (!bins.brute) {
    std::vector<std::size_t> binidx(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      binidx[k] = bins.index(p, k);
      ++start[binidx[k] + 1];
    }
    for (std::size_t b = 0; b < bins.count(); ++b) start[b + 1] += start[b];
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) perm[fill[binidx[k]]++] = static_cast<std::int32_t>(k);
  } else {
    std::iota(perm.begin(), perm.end(), 0);
    start[1] = n;
  }
  for (std::size_t k = 0; k < n; ++k) inv[perm[k]] = static_cast<std::int32_t>(k);
  // every per-sphere array permuted, the arrays shared among the threads
  std::vector<std::vector<double>*> arrays;
  for (auto* arr : {&p.s, &p.v, &p.w, &p.f, &p.t})
    for (auto& c : *arr) arrays.push_back(&c);
  for (auto& c : p.q) arrays.push_back(&c);
  for (auto* a : {&p.r, &p.m, &p.inv_m, &p.inv_I}) arrays.push_back(a);
  const int n_arrays = static_cast<int>(arrays.size());
#pragma omp parallel if (n > 20000)
  {
    std::vector<double> tmp(n);
#pragma omp for schedule(dynamic, 1)
    for (int a = 0; a < n_arrays; ++a) {
      std::vector<double>& v = *arrays[static_cast<std::size_t>(a)];
      for (std::size_t k = 0; k < n; ++k) tmp[k] = v[perm[k]];
      v.swap(tmp);
    }
  }
  std::vector<std::int64_t> ti(n);
  for (std::size_t k = 0; k < n; ++k) ti[k] = p.id[perm[k]];
  p.id.swap(ti);
  return inv;
}

// The pairs of the old list that carry history, keyed by their new (i < j) indices.
struct OldPair { std::uint64_t key; std::int32_t idx; bool flip; };
std::uint64_t pair_key(std::int32_t a, std::int32_t b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}
std::vector<OldPair> history_index(const Pairs& pairs, const std::vector<std::int32_t>& inv) {
  std::vector<OldPair> old;
  old.reserve(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!pairs.touching[k] && !pairs.bridge[k]) continue;
    std::int32_t a = inv[pairs.i[k]], b = inv[pairs.j[k]];
    bool flip = false;
    if (a > b) { std::swap(a, b); flip = true; }
    old.push_back({pair_key(a, b), static_cast<std::int32_t>(k), flip});
  }
  std::sort(old.begin(), old.end(), [](const OldPair& x, const OldPair& y) { return x.key < y.key; });
  return old;
}

struct Candidate { std::int32_t i, j; std::int8_t sx, sy, sz; bool near; };

// The candidate pairs, per fixed chunk of spheres (concatenated in order: sorted by i).
std::vector<std::vector<Candidate>> find_candidates(const Particles& p, const Mat3& H, const Bins& bins,
                                                    const std::vector<std::size_t>& start, double gap,
                                                    double far_gap, double skin) {
  const std::size_t n = p.size();
  std::vector<std::vector<Candidate>> chunks(kChunks);
  const auto& nb = bins.nb;
#pragma omp parallel for schedule(static) if (n > 2000)
  for (int c = 0; c < kChunks; ++c) {
    const std::size_t b0 = n * c / kChunks, b1 = n * (c + 1) / kChunks;
    auto& out = chunks[c];
    auto test = [&](std::size_t i, std::size_t j, int sx, int sy, int sz) {
      const Vec3 ds(p.s[0][j] + sx - p.s[0][i], p.s[1][j] + sy - p.s[1][i], p.s[2][j] + sz - p.s[2][i]);
      const double rc = p.r[i] + p.r[j] + gap + skin, rf = p.r[i] + p.r[j] + far_gap + skin;
      const double d2 = (H * ds).squaredNorm();
      if (d2 < rf * rf)
        out.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), static_cast<std::int8_t>(sx),
                       static_cast<std::int8_t>(sy), static_cast<std::int8_t>(sz), d2 < rc * rc});
    };
    for (std::size_t i = b0; i < b1; ++i) {
      if (bins.brute) {  // every j > i at its nearest periodic image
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
                const double dd = (H * ds).squaredNorm();
                if (dd < bd) { bd = dd; best[0] = base[0] + ax; best[1] = base[1] + ay; best[2] = base[2] + az; }
              }
          test(i, j, best[0], best[1], best[2]);
        }
        continue;
      }
      const int bx = bins.of(p, i, 0), by = bins.of(p, i, 1), bz = bins.of(p, i, 2);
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
  return chunks;
}

// Pair `to` of the new list takes the history of pair `from` of the old one (flip: i and j swapped).
void carry_history(Pairs& np, std::size_t to, const Pairs& old, std::size_t from, bool flip, const ListBuild& b) {
  const double sg = flip ? -1.0 : 1.0;
  for (int d = 0; d < 3; ++d) {
    np.fs[d][to] = sg * old.fs[d][from];
    np.nprev[d][to] = sg * old.nprev[d][from];
    if (b.rolling) np.rolling[d][to] = sg * old.rolling[d][from];
  }
  np.touching[to] = old.touching[from];
  np.bridge[to] = old.bridge[from];
  if (b.wet && np.bridge[to]) np.capillary.carry(to, old.capillary, from);  // the bridge survives
}

}  // namespace

void build_pairs(Particles& p, Pairs& pairs, const Mat3& H, const ListBuild& b, const ContactLaws& laws) {
  const std::size_t n = p.size();
  for (int d = 0; d < 3; ++d)  // wrap into the primary cell
    for (std::size_t k = 0; k < n; ++k) {
      double& x = p.s[d][k];
      x -= std::floor(x);
      if (x >= 1.0) x = 0.0;
    }
  const double far_gap = std::max(b.gap, b.bridge_gap);
  const Bins bins = make_bins(H, 2.0 * b.r_max + far_gap + b.skin, n);
  std::vector<std::size_t> start;
  const std::vector<std::int32_t> inv = sort_by_bin(p, bins, start);
  for (int d = 0; d < 3; ++d) p.sref[d] = p.s[d];
  const std::vector<OldPair> old = history_index(pairs, inv);
  // the old pairs of sphere a (new index, the smaller one of the pair): [first_old[a], first_old[a + 1])
  std::vector<std::int32_t> first_old(n + 1, 0);
  for (const OldPair& o : old) ++first_old[(o.key >> 32) + 1];
  for (std::size_t a = 0; a < n; ++a) first_old[a + 1] += first_old[a];
  const auto chunks = find_candidates(p, H, bins, start, b.gap, far_gap, b.skin);
  // per chunk of candidates, in order: the listed ones (near, or far with a bridge) and the old
  // pair each one continues (null: none)
  struct Kept { const Candidate* cd; const OldPair* from; };
  std::vector<std::vector<Kept>> kept(chunks.size());
  const int n_chunks = static_cast<int>(chunks.size());
#pragma omp parallel for schedule(static) if (n > 2000)
  for (int c = 0; c < n_chunks; ++c) {
    auto& out = kept[static_cast<std::size_t>(c)];
    out.reserve(chunks[static_cast<std::size_t>(c)].size());
    for (const Candidate& cd : chunks[static_cast<std::size_t>(c)]) {
      const OldPair* o = nullptr;
      const std::uint64_t key = pair_key(cd.i, cd.j);
      for (std::int32_t e = first_old[cd.i]; e < first_old[cd.i + 1]; ++e)
        if (old[static_cast<std::size_t>(e)].key == key) { o = &old[static_cast<std::size_t>(e)]; break; }
      if (cd.near || (o && pairs.bridge[static_cast<std::size_t>(o->idx)])) out.push_back({&cd, o});
    }
  }
  std::vector<std::size_t> first_kept(kept.size() + 1, 0);
  for (std::size_t c = 0; c < kept.size(); ++c) first_kept[c + 1] = first_kept[c] + kept[c].size();
  Pairs np;
  np.resize(first_kept.back());
  if (b.wet) np.size_wet();
  if (b.rolling) np.size_rolling();
  laws.normal.visit([&](const auto& normal) {
#pragma omp parallel for schedule(static) if (n > 2000)
    for (int c = 0; c < n_chunks; ++c) {
      std::size_t k = first_kept[static_cast<std::size_t>(c)];
      for (const Kept& kp : kept[static_cast<std::size_t>(c)]) {
        const Candidate& cd = *kp.cd;
        np.i[k] = cd.i; np.j[k] = cd.j;
        np.shift[0][k] = cd.sx; np.shift[1][k] = cd.sy; np.shift[2][k] = cd.sz;
        np.kn[k] = normal.pair_coefficient(p.r[cd.i], p.r[cd.j]);
        if (kp.from) carry_history(np, k, pairs, static_cast<std::size_t>(kp.from->idx), kp.from->flip, b);
        ++k;
      }
    }
  });
  pairs = std::move(np);
  index_pairs(n, pairs);
}

namespace {
// The force pass's hot index: pairs of particle i are [ioff[i], ioff[i+1]), j and shift packed.
void index_partners(std::size_t n, Pairs& q) {
  const std::size_t total = q.size();
  q.ioff.assign(n + 1, 0);
  for (std::size_t k = 0; k < total; ++k) ++q.ioff[q.i[k] + 1];
  for (std::size_t k = 0; k < n; ++k) q.ioff[k + 1] += q.ioff[k];
  q.partner.resize(total);
  for (std::size_t k = 0; k < total; ++k) {
    Pairs::PartnerImage& e = q.partner[k];
    e.j = q.j[k];
    e.sx = static_cast<std::int8_t>(q.shift[0][k]);
    e.sy = static_cast<std::int8_t>(q.shift[1][k]);
    e.sz = static_cast<std::int8_t>(q.shift[2][k]);
    e.pad = 0;
    if (static_cast<double>(e.sx) != q.shift[0][k] || static_cast<double>(e.sy) != q.shift[1][k] ||
        static_cast<double>(e.sz) != q.shift[2][k])
      throw std::logic_error("pair image shift not a small integer");
  }
}

// Pair offsets of the fixed chunks, and the boundary pairs (j in a later chunk than i) per j.
void index_boundary(std::size_t n, Pairs& q) {
  const std::size_t total = q.size();
  q.pchunk.assign(kPartChunks + 1, 0);
  {
    std::size_t k = 0;
    for (int c = 0; c <= kPartChunks; ++c) {
      const std::size_t a = n * c / kPartChunks;
      while (k < total && static_cast<std::size_t>(q.i[k]) < a) ++k;
      q.pchunk[c] = static_cast<std::int32_t>(c == kPartChunks ? total : k);
    }
  }
  auto chunk_end = [&](std::size_t i) {  // end of the particle chunk holding i
    std::size_t c = i * kPartChunks / std::max<std::size_t>(n, 1);
    while (c + 1 < static_cast<std::size_t>(kPartChunks) && n * (c + 1) / kPartChunks <= i) ++c;
    while (c > 0 && n * c / kPartChunks > i) --c;
    return n * (c + 1) / kPartChunks;
  };
  q.boff.assign(n + 1, 0);
  std::vector<std::uint8_t> isb(total, 0);
  for (std::size_t k = 0; k < total; ++k)
    if (static_cast<std::size_t>(q.j[k]) >= chunk_end(static_cast<std::size_t>(q.i[k]))) {
      isb[k] = 1;
      ++q.boff[q.j[k] + 1];
    }
  for (std::size_t k = 0; k < n; ++k) q.boff[k + 1] += q.boff[k];
  q.bent.resize(q.boff[n]);
  std::vector<std::int32_t> fill(q.boff.begin(), q.boff.end() - 1);
  for (std::size_t k = 0; k < total; ++k)
    if (isb[k]) q.bent[fill[q.j[k]]++] = static_cast<std::int32_t>(k);
  q.bpos.assign(total, -1);
  for (std::size_t e = 0; e < q.bent.size(); ++e) q.bpos[static_cast<std::size_t>(q.bent[e])] = static_cast<std::int32_t>(e);
  q.bout.assign(q.bent.size(), Pairs::BoundaryOut{});
}
}  // namespace

void index_pairs(std::size_t n, Pairs& q) {
  const std::size_t total = q.size();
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
  for (std::size_t k = 1; k < total; ++k)  // the build produces them sorted by i
    if (q.i[k] < q.i[k - 1]) throw std::logic_error("pair list not sorted by i");
  index_partners(n, q);
  index_boundary(n, q);
}

bool list_invalid(const Mat3& H, const Mat3& H_build, double max_disp, const ListBuild& b) {
  const Mat3 E = H * H_build.inverse() - Mat3::Identity();
  const double cut = 2.0 * b.r_max + std::max(b.gap, b.bridge_gap) + b.skin;
  return 2.0 * max_disp + E.norm() * cut > b.skin;
}

std::array<std::int64_t, kPartChunks> chunk_weights(const Pairs& pairs) {
  std::array<std::int64_t, kPartChunks> w;
  w.fill(1);  // no pair index yet: equal chunks
  if (pairs.pchunk.size() == static_cast<std::size_t>(kPartChunks) + 1)
    for (int c = 0; c < kPartChunks; ++c) w[c] = pairs.pchunk[c + 1] - pairs.pchunk[c];
  return w;
}

}  // namespace munsat::runtime
