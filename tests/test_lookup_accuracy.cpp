// Lookup accuracy against the direct solve (BridgeFamily::stable_at_gap, an independent
// reference) at random off-grid points, at the DEFAULT table's resolution.
//
// CI budget: the full default table is not generated here. Each test generates a sub-box of the
// default grid (tables/water_glass.toml, the same nodes), and samples points whose interpolation
// stencils (6 nodes per axis across theta, u*, r) lie inside the sub-box: the lookup there is
// identical to the lookup in the full default table. The boxes cover the hardest corners:
//   HighThetaHighSuction: theta in [54, 60] deg, u* in [~1300, 5000] (the end), r in [1, ~2.1] (the end)
//   LowThetaLowSuctionLargeR: theta in [0, 9] deg (the end), u* in [1 (the end), ~3], r in [~3.6, 10] (the end)
// and the wet benchmark scene's box (theta 0, u* 19-21, r 1-1.105, bridges mostly at contact):
//   Eq4TensorsAndIdentityAtTheWetBenchmarkBox: every Eq. 4 quantity per bridge and the Eq. 4 vs
//   Eq. 5 agreement of a synthetic packing of such bridges, against direct solves.
// (the full default domain is covered by bench/lookup/lookup_accuracy, see its report).
// Gaps: contact, within 1 % of rupture, and uniform; theta, u*, r between nodes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "common/table_lookup.hpp"
#include "tablegen/bridge_family.hpp"
#include "tests/default_grid_box.hpp"

using namespace munsat;

namespace {

// The lookup accuracy bounds at the default resolution (tables/water_glass.toml).
constexpr double kForceBound = 1e-4;
constexpr double kVolumeBound = 1e-3;

using default_grid::default_spec;

TableData generate_box(std::size_t u0, std::size_t nu, std::size_t t0, std::size_t nt, std::size_t r0, std::size_t nr) {
  std::size_t invalid = 0;
  TableData t = default_grid::generate_box(u0, nu, t0, nt, r0, nr, &invalid);
  EXPECT_EQ(invalid, 0u);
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
  const Box b{54.0, 60.0, t.ustar[2], t.ustar.back(), 1.0, t.r[4]};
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

// The wet benchmark scene (bench/wet/wet_identity_check.py: theta 0, radii 11.9-13.1 um, u* 19-21,
// r = R2/R1 in [1, 1.105], nearly every bridge at contact). The lookup's Eq. 4 quantities against
// the direct solve (BridgeFamily, the table generator's solver: an independent reference for the
// interpolation), bridge by bridge, and Eq. 4 vs Eq. 5 summed over a synthetic packing of 600 such
// bridges with random axes (90 % at contact, the rest at gaps up to 0.99 d_rupt), as
// WetCoupling::measure sums them. The scene target is 1e-6; the per-bridge bounds are
// about 2-3x the measured worst (bench/results/wet_identity_check.md), all below it. The table's
// r node at 1.136 and the log interpolation of the positive tensors are what keep contact bridges
// in the end interval of the r axis within these bounds.
TEST(LookupAccuracy, Eq4TensorsAndIdentityAtTheWetBenchmarkBox) {
  constexpr double kPi = 3.14159265358979323846, kGamma = 0.073, kUc = 116775.0;
  constexpr double kRmin = 11.875e-6, kRmax = 13.125e-6;
  const auto spec = default_spec();
  // u* stencils for [19, 21] lie in nodes 8..14 of the default axis; r in [1, 1.105] in 0..5.
  ASSERT_LT(spec.ustar[10], 19.0);
  ASSERT_GT(spec.ustar[12], 21.0);
  ASSERT_GT(spec.r[1], kRmax / kRmin);
  const TableData t = generate_box(8, 7, 0, 6, 0, 6);
  SliceRequest req{0.0, kUc * kRmin / kGamma, kUc * kRmax / kGamma, 1.0, kRmax / kRmin, interp::Method::kCubic};
  const auto slice = TableSlice::from_data(t, req);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  using M3 = Eigen::Matrix3d;
  M3 eq4_l = M3::Zero(), eq5_l = M3::Zero(), eq4_d = M3::Zero(), eq5_d = M3::Zero();
  double worst_f = 0, worst_v = 0, worst_ssw = 0, worst_saw = 0, worst_gamma = 0, worst_id_contact = 0, worst_id_gap = 0;
  const int n = 600;
  for (int k = 0; k < n; ++k) {
    const double ra = kRmin + (kRmax - kRmin) * U(rng), rb = kRmin + (kRmax - kRmin) * U(rng);
    const double R2 = std::max(ra, rb), R1 = std::min(ra, rb), r = R2 / R1, ustar = kUc * R2 / kGamma;
    const tablegen::BridgeFamily fam({r, 0.0, ustar}, tablegen::SolverAccuracy{1e-11});
    const double gap = k % 10 == 9 ? 0.99 * fam.rupture_gap() * U(rng) : 0.0;
    const auto d = fam.stable_at_gap(gap);
    ASSERT_TRUE(d.has_value());
    const BridgeProperties l = slice->curve(r, ustar)->properties(gap);
    // per bridge: each quantity's deviation as its share of the identity's scale 2 pi F* l*
    const double ls = 1.0 / r + 1.0 + gap, scale = 2.0 * kPi * d->force * ls;
    auto dev = [](const AxialTensor& a, const AxialTensor& b) {
      return std::max(std::abs(a.axial - b.axial), std::abs(a.transverse - b.transverse));
    };
    worst_f = std::max(worst_f, std::abs(l.force / d->force - 1));
    worst_v = std::max(worst_v, ustar * std::abs(l.volume - d->volume) / scale);
    worst_ssw = std::max(worst_ssw, ustar * dev(l.mu_Ssw, d->mu_Ssw) / scale);
    worst_saw = std::max(worst_saw, dev(l.mu_Saw, d->mu_Saw) / scale);
    worst_gamma = std::max(worst_gamma, dev(l.mu_Gamma, d->mu_Gamma) / scale);
    auto tensor4 = [&](const BridgeProperties& p, const Eigen::Vector3d& e) {
      const double ax = ustar * (p.mu_Vw.axial + p.mu_Ssw.axial) + p.mu_Saw.axial + p.mu_Gamma.axial;
      const double tr = ustar * (p.mu_Vw.transverse + p.mu_Ssw.transverse) + p.mu_Saw.transverse + p.mu_Gamma.transverse;
      const M3 ee = e * e.transpose();
      return M3(kGamma * R2 * R2 * (ax * ee + tr * (M3::Identity() - ee)));
    };
    auto tensor5 = [&](const BridgeProperties& p, const Eigen::Vector3d& e) {
      return M3(2.0 * kPi * kGamma * R2 * p.force * (R1 + R2 + gap * R2) * e * e.transpose());
    };
    const Eigen::Vector3d x(1.0, 0.0, 0.0);
    const double id = (tensor4(l, x) - tensor5(l, x)).norm() / tensor5(*d, x).norm();
    (gap == 0.0 ? worst_id_contact : worst_id_gap) = std::max(gap == 0.0 ? worst_id_contact : worst_id_gap, id);
    Eigen::Vector3d e(2.0 * U(rng) - 1.0, 2.0 * U(rng) - 1.0, 2.0 * U(rng) - 1.0);
    e.normalize();
    eq4_l += tensor4(l, e);
    eq5_l += tensor5(l, e);
    eq4_d += tensor4(*d, e);
    eq5_d += tensor5(*d, e);
  }
  const double ref = eq5_d.norm();
  const double rel_l = (eq4_l - eq5_l).norm() / ref, rel_d = (eq4_d - eq5_d).norm() / ref;
  const double rel_4 = (eq4_l - eq4_d).norm() / ref, rel_5 = (eq5_l - eq5_d).norm() / ref;
  std::printf("wet benchmark box, %d bridges: per bridge worst F* %.2e; shares of the identity: u* V* %.2e, u* mu_Ssw "
              "%.2e, mu_Saw %.2e, mu_Gamma %.2e; identity with looked-up values %.2e at contact, %.2e at a gap\n",
              n, worst_f, worst_v, worst_ssw, worst_saw, worst_gamma, worst_id_contact, worst_id_gap);
  std::printf("  packing: Eq.4 vs Eq.5 with the lookup %.2e (direct %.2e); lookup vs direct: Eq.4 %.2e, Eq.5 %.2e\n",
              rel_l, rel_d, rel_4, rel_5);
  EXPECT_LE(worst_f, 2e-7);
  EXPECT_LE(worst_v, 1e-7);
  EXPECT_LE(worst_ssw, 4e-7);
  EXPECT_LE(worst_saw, 1e-7);
  EXPECT_LE(worst_gamma, 4e-7);
  EXPECT_LE(worst_id_contact, 5e-7);
  EXPECT_LE(worst_id_gap, 1e-6);
  EXPECT_LE(rel_d, 1e-9);
  EXPECT_LE(rel_l, 3e-7);
  EXPECT_LE(rel_4, 3e-7);
  EXPECT_LE(rel_5, 3e-7);
}
