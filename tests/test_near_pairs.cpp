// The near-pair count of coordination_near (runtime/near_pairs.hpp) against an all-pairs count
// with explicit periodic images (every image within one cell, not the minimum-image shortcut), in
// an orthogonal and a sheared cell; and two spheres placed just inside and just outside the range.
#include <gtest/gtest.h>

#include <random>

#include "runtime/near_pairs.hpp"

using namespace munsat::runtime;

namespace {

// All pairs, every image shift in {-1, 0, 1}^3: counts a pair once if any image is close.
std::int64_t brute_force(const Particles& p, const Mat3& H, double range) {
  std::int64_t c = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double lim = (1.0 + range) * (p.r[i] + p.r[j]);
      bool near = false;
      for (int a = -1; a <= 1 && !near; ++a)
        for (int b = -1; b <= 1 && !near; ++b)
          for (int d = -1; d <= 1 && !near; ++d) {
            const Vec3 ds(p.s[0][j] - p.s[0][i] + a, p.s[1][j] - p.s[1][i] + b, p.s[2][j] - p.s[2][i] + d);
            near = (H * ds).norm() < lim;
          }
      c += near;
    }
  return c;
}

Particles random_spheres(std::size_t n, unsigned seed) {
  Particles p;
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0), r(0.8e-3, 1.2e-3);
  for (std::size_t k = 0; k < n; ++k) p.add(Vec3(u(g), u(g), u(g)), r(g), 2650.0, static_cast<std::int64_t>(k));
  return p;
}

}  // namespace

TEST(NearPairs, CellListCountEqualsAllPairsWithImages) {
  for (int sheared = 0; sheared < 2; ++sheared) {
    Mat3 H = Mat3::Identity() * 0.02;  // 2 cm cell, radii ~1 mm: 6+ bins per axis
    if (sheared) { H(0, 1) = 0.006; H(1, 2) = -0.004; }
    const Particles p = random_spheres(3000, 7 + sheared);
    for (double range : {0.0, 0.01, 0.2}) {
      const std::int64_t ref = brute_force(p, H, range);
      EXPECT_GT(ref, 100) << range;
      EXPECT_EQ(count_near_pairs(p, H, range), ref) << "sheared " << sheared << ", range " << range;
    }
  }
  // a cell with fewer than 3 bins along an axis: the all-pairs path
  const Particles small = random_spheres(40, 3);
  const Mat3 H = Mat3::Identity() * 0.005;
  EXPECT_EQ(count_near_pairs(small, H, 0.01), brute_force(small, H, 0.01));
}

TEST(NearPairs, TwoSpheresAtTheEdgeOfTheRange) {
  const double R1 = 1e-3, R2 = 2e-3, L = 0.05, range = 0.01;
  const double edge = (1.0 + range) * (R1 + R2);
  for (double f : {1.0 - 1e-9, 1.0 + 1e-9}) {
    Particles p;
    p.add(Vec3(0.01 / L, 0.5, 0.5), R1, 2650.0, 0);
    p.add(Vec3((0.01 + f * edge) / L, 0.5, 0.5), R2, 2650.0, 1);
    EXPECT_EQ(count_near_pairs(p, Mat3::Identity() * L, range), f < 1.0 ? 1 : 0) << f;
  }
}
