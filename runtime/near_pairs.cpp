// Cell-list count of near pairs (runtime/near_pairs.hpp): bins in reduced coordinates at least as
// wide, in real space, as the largest cut-off (face distances of the cell, so sheared cells are
// handled); an all-pairs loop when an axis has fewer than 3 bins.
#include "runtime/near_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace munsat::runtime {

std::int64_t count_near_pairs(const Particles& p, const Mat3& H, double range) {
  const std::size_t n = p.size();
  if (n < 2) return 0;
  double r_max = 0.0;
  for (double r : p.r) r_max = std::max(r_max, r);
  const double cut = (1.0 + range) * 2.0 * r_max;
  const Mat3 Hi = H.inverse();
  std::vector<Vec3> s(n);
  for (std::size_t k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) s[k][d] = p.s[d][k] - std::floor(p.s[d][k]);
  // pair i, j with reduced separation ds (the image already chosen)
  const auto near = [&](std::size_t i, std::size_t j, const Vec3& ds) {
    const double lim = (1.0 + range) * (p.r[i] + p.r[j]);
    return (H * ds).squaredNorm() < lim * lim;
  };
  int nb[3];
  for (int d = 0; d < 3; ++d) nb[d] = static_cast<int>(std::floor(1.0 / (Hi.row(d).norm() * cut)));
  std::int64_t count = 0;
  if (std::min({nb[0], nb[1], nb[2]}) < 3) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        Vec3 ds = s[j] - s[i];
        for (int d = 0; d < 3; ++d) ds[d] -= std::round(ds[d]);  // minimum image
        count += near(i, j, ds);
      }
    return count;
  }
  const auto bin_of = [&](const Vec3& x, int d) { return std::min(nb[d] - 1, static_cast<int>(x[d] * nb[d])); };
  const std::size_t nbins = static_cast<std::size_t>(nb[0]) * nb[1] * nb[2];
  std::vector<std::int32_t> start(nbins + 1, 0), order(n);
  std::vector<std::size_t> bin(n);
  for (std::size_t k = 0; k < n; ++k) {
    bin[k] = (static_cast<std::size_t>(bin_of(s[k], 0)) * nb[1] + bin_of(s[k], 1)) * nb[2] + bin_of(s[k], 2);
    ++start[bin[k] + 1];
  }
  for (std::size_t b = 0; b < nbins; ++b) start[b + 1] += start[b];
  std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < n; ++k) order[static_cast<std::size_t>(fill[bin[k]]++)] = static_cast<std::int32_t>(k);
  // With 3 or more bins per axis and bins at least a cut-off wide, a pair closer than its cut-off
  // lies in neighbouring bins, and its image is the one the bin offset gives: s_j - s_i, shifted
  // by one cell where the neighbouring bin wraps around.
  for (std::size_t i = 0; i < n; ++i) {
    const int bi[3] = {bin_of(s[i], 0), bin_of(s[i], 1), bin_of(s[i], 2)};
    for (int d0 = -1; d0 <= 1; ++d0)
      for (int d1 = -1; d1 <= 1; ++d1)
        for (int d2 = -1; d2 <= 1; ++d2) {
          const int off[3] = {d0, d1, d2};
          int nbin[3];
          Vec3 shift;
          for (int d = 0; d < 3; ++d) {
            const int k = bi[d] + off[d];
            nbin[d] = k < 0 ? k + nb[d] : (k >= nb[d] ? k - nb[d] : k);
            shift[d] = k < 0 ? -1.0 : (k >= nb[d] ? 1.0 : 0.0);
          }
          const std::size_t b = (static_cast<std::size_t>(nbin[0]) * nb[1] + nbin[1]) * nb[2] + nbin[2];
          for (std::int32_t e = start[b]; e < start[b + 1]; ++e) {
            const std::size_t j = static_cast<std::size_t>(order[static_cast<std::size_t>(e)]);
            if (j > i) count += near(i, j, s[j] - s[i] + shift);
          }
        }
  }
  return count;
}

}  // namespace munsat::runtime
