// Lookup accuracy against the direct solve (BridgeFamily::stable_at_gap, an independent
// reference) at random off-grid points, at the DEFAULT table's resolution.
//
// CI budget: the full default table is not generated here. Each test generates a sub-box of the
// default grid (tables/water_glass.toml, the same nodes), and samples points whose interpolation
// stencils (6 nodes per axis across theta, u*, r) lie inside the sub-box: the lookup there is
// identical to the lookup in the full default table. The boxes cover the hardest corners:
//   HighThetaHighSuction: theta in [54, 60] deg, u* in [~1300, 5000] (the end), r in [1, ~2.1] (the end)
//   LowThetaLowSuctionLargeR: theta in [0, 9] deg (the end), u* in [1 (the end), ~3], r in [~3.6, 10] (the end)
// (the full default domain is covered by bench/lookup/lookup_accuracy, see its report).
// Gaps: contact, within 1 % of rupture, and uniform; theta, u*, r between nodes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "common/table_lookup.hpp"
#include "tablegen/bridge_family.hpp"
#include "tablegen/table_generator.hpp"
#include "tablegen/table_spec.hpp"

using namespace munsat;

namespace {

// Bounds of issue 3 at the default resolution.
constexpr double kForceBound = 1e-4;
constexpr double kVolumeBound = 1e-3;

tablegen::TableSpec default_spec() {
  return tablegen::load_table_spec(std::string(MUNSAT_SOURCE_DIR) + "/tables/water_glass.toml");
}

std::vector<double> sub(const std::vector<double>& v, std::size_t first, std::size_t count) {
  return {v.begin() + long(first), v.begin() + long(std::min(v.size(), first + count))};
}

TableData generate_box(std::size_t u0, std::size_t nu, std::size_t t0, std::size_t nt, std::size_t r0, std::size_t nr) {
  tablegen::TableSpec s = default_spec();
  s.ustar = sub(s.ustar, u0, nu);
  s.theta_deg = sub(s.theta_deg, t0, nt);
  s.r = sub(s.r, r0, nr);
  tablegen::GenerateOptions opt;
  opt.progress = false;
  opt.threads = 2;
  tablegen::GenerateSummary sum;
  TableData t = tablegen::generate_table(s, opt, sum);
  EXPECT_EQ(sum.invalid_points, 0u);
  return t;
}

struct Box {
  double t_lo, t_hi, u_lo, u_hi, r_lo, r_hi;
};

struct Result {
  double worst_f = 0, worst_v = 0;
  std::size_t n = 0, near_rupture = 0, contact = 0;
};

Result check(const TableData& table, const Box& b, std::size_t families, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  Result res;
  for (std::size_t i = 0; i < families; ++i) {
    const double theta = b.t_lo + (b.t_hi - b.t_lo) * U(rng);
    const double a = U(rng), c = U(rng);
    const double ustar = a < 0.15 ? b.u_hi : b.u_lo * std::pow(b.u_hi / b.u_lo, U(rng));
    const double r = c < 0.15 ? b.r_lo : b.r_lo * std::pow(b.r_hi / b.r_lo, U(rng));
    const tablegen::BridgeFamily fam({r, theta, ustar}, tablegen::SolverAccuracy{1e-11});
    SliceRequest req{theta, ustar, ustar, r, r, interp::Method::kCubic};
    const auto curve = TableSlice::from_data(table, req)->curve(r, ustar);
    const double dr = fam.rupture_gap();
    for (int k = 0; k < 3; ++k) {
      const double gap = k == 0 ? 0.0 : k == 1 ? dr * (1.0 - 0.01 * U(rng)) : dr * U(rng);
      const auto direct = fam.stable_at_gap(gap);
      EXPECT_TRUE(direct.has_value()) << gap;
      if (!direct) continue;
      EXPECT_FALSE(curve->ruptured(gap)) << "theta " << theta << " u* " << ustar << " r " << r << " gap " << gap;
      double f, v;
      curve->force_volume_star(gap, f, v);
      const double ef = std::abs(f / direct->force - 1), ev = std::abs(v / direct->volume - 1);
      EXPECT_LE(ef, kForceBound) << "F* at theta " << theta << " u* " << ustar << " r " << r << " gap " << gap
                                 << " (d_rupt " << dr << ")";
      EXPECT_LE(ev, kVolumeBound) << "V* at theta " << theta << " u* " << ustar << " r " << r << " gap " << gap;
      res.worst_f = std::max(res.worst_f, ef);
      res.worst_v = std::max(res.worst_v, ev);
      ++res.n;
      res.near_rupture += k == 1;
      res.contact += k == 0;
    }
  }
  return res;
}

}  // namespace

TEST(LookupAccuracy, HighThetaHighSuction) {
  const auto spec = default_spec();
  // The last 8 theta nodes (50..64), the top 8 u* nodes, the first 7 r nodes.
  const std::size_t t0 = spec.theta_deg.size() - 8;
  ASSERT_EQ(spec.theta_deg[t0], 50.0);
  const TableData t = generate_box(spec.ustar.size() - 8, 8, t0, 8, 0, 7);
  const Box b{54.0, 60.0, t.ustar[2], t.ustar.back(), 1.0, t.r[3]};
  const Result r = check(t, b, 60, 42);
  EXPECT_EQ(r.n, 180u);
  RecordProperty("worst_force", std::to_string(r.worst_f));
  RecordProperty("worst_volume", std::to_string(r.worst_v));
  std::printf("high theta/high u*: %zu points (%zu within 1 %% of rupture, %zu at contact): worst F* %.2e, V* %.2e\n",
              r.n, r.near_rupture, r.contact, r.worst_f, r.worst_v);
}

TEST(LookupAccuracy, LowThetaLowSuctionLargeR) {
  const auto spec = default_spec();
  const TableData t = generate_box(0, 7, 0, 7, spec.r.size() - 7, 7);
  const Box b{0.0, t.theta_deg[3], 1.0, t.ustar[3], t.r[2], t.r.back()};
  const Result r = check(t, b, 60, 7);
  EXPECT_EQ(r.n, 180u);
  std::printf("low theta/low u*/large r: %zu points (%zu within 1 %% of rupture, %zu at contact): worst F* %.2e, V* %.2e\n",
              r.n, r.near_rupture, r.contact, r.worst_f, r.worst_v);
}
