// Two spheres and one capillary bridge in the wet DEM kernel: the force on the spheres
// equals the direct solve of munsat::tablegen::BridgeFamily (2 pi gamma R2 F*) at several gaps,
// the bridge breaks exactly at the rupture distance and does not re-form until contact, overlap
// is evaluated at contact (the contact spring acts on top), and the bridge survives Verlet-list
// rebuilds.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/engine.hpp"
#include "runtime/wet_coupling.hpp"
#include "tablegen/bridge_family.hpp"
#include "tests/wet_test_support.hpp"

using namespace munsat;
using namespace munsat::runtime;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct TwoSpheres {
  Engine eng;
  std::unique_ptr<WetCoupling> wet;
  double R1, R2, L;
  TwoSpheres(double r1, double r2, double u_c, double theta = 0.0) : R1(r1), R2(r2) {
    L = 40.0 * std::max(r1, r2);
    EngineParams ep;
    eng.set_params(ep);
    eng.H = L * Mat3::Identity();
    eng.edit_particles().add(Vec3(0.5, 0.5, 0.5), r1, ep.density, 0);
    eng.edit_particles().add(Vec3(0.5 + (r1 + r2) * 1.5 / L, 0.5, 0.5), r2, ep.density, 1);
    wet = std::make_unique<WetCoupling>(wet_test::table_path(), wet_test::kGamma, theta, std::min(r1, r2),
                                        std::max(r1, r2), u_c, "u_c");
    wet->attach(eng);
    eng.update_dt();
  }
  std::size_t idx(std::int64_t id) const { return eng.particles().id[0] == id ? 0 : 1; }
  // Puts sphere 1 at surface gap D (m) from sphere 0 along x (D < 0: overlap), forces recomputed.
  void at_gap(double D, bool rebuild = false) {
    const std::size_t a = idx(0), b = idx(1);
    eng.edit_particles().s[0][b] = eng.particles().s[0][a] + (R1 + R2 + D) / L;
    for (int d = 1; d < 3; ++d) eng.edit_particles().s[d][b] = eng.particles().s[d][a];
    eng.invalidate_kinematics();
    if (rebuild) eng.need_build = true;
    eng.compute_forces();
  }
  // x-force on sphere 1 (positive: pushed away from sphere 0).
  double fx1() const { return eng.particles().f[0][idx(1)]; }
  bool bridged() const {
    for (std::size_t k = 0; k < eng.pairs.size(); ++k)
      if (eng.pairs.bridge[k]) return true;
    return false;
  }
  const PairBridge* bridge() const {
    for (std::size_t k = 0; k < eng.pairs.size(); ++k)
      if (eng.pairs.bridge[k]) return &eng.pairs.capillary.bridge[k];
    return nullptr;
  }
};

double direct_force_n(double R1, double R2, double u_c, double D, double theta = 0.0) {
  const double Rl = std::max(R1, R2), Rs = std::min(R1, R2);
  tablegen::BridgeFamily fam({Rl / Rs, theta, u_c * Rl / wet_test::kGamma});
  const auto b = fam.stable_at_gap(std::max(D, 0.0) / Rl);
  EXPECT_TRUE(b.has_value()) << "no direct bridge at D = " << D;
  return b ? 2.0 * kPi * wet_test::kGamma * Rl * b->force : 0.0;
}

}  // namespace

// At a table node (r = 1, u* = 20, theta = 0) the lookup is exact at the s nodes of its gap
// grid and cubic Hermite between them: the DEM force on the spheres matches the direct solve to
// the solver tolerance at the nodes and within the s-interpolation error between them.
TEST(WetTwoSpheres, ForceEqualsDirectSolveAtTableNode) {
  const double R = 12.5e-6;
  TwoSpheres t(R, R, wet_test::kUc);
  t.at_gap(-1e-3 * R);  // touch: the bridge forms
  ASSERT_TRUE(t.bridged());
  const PairCurve& c = t.bridge()->curve();
  ASSERT_EQ(c.min_gap, 0.0);
  const double n_seg = c.n_seg;
  double worst_node = 0.0, worst_mid = 0.0;
  for (int j = 1; j < static_cast<int>(n_seg); ++j)
    for (double h : {0.0, 0.5}) {
      const double s = (j + h) / n_seg;
      const double D = (c.rupture_gap - s * s * c.rupture_gap) * R;
      t.at_gap(D);
      ASSERT_TRUE(t.bridged()) << D;
      const double F = direct_force_n(R, R, wet_test::kUc, D);
      const double rel = std::abs(-t.fx1() - F) / F;
      (h == 0.0 ? worst_node : worst_mid) = std::max(h == 0.0 ? worst_node : worst_mid, rel);
    }
  std::printf("two spheres r = 1, u* = 20: worst |F - F_direct|/F_direct at s nodes %.3g, mid-segments %.3g\n",
              worst_node, worst_mid);
  EXPECT_LT(worst_node, 1e-7);  // table solved at rel_tol 1e-10, direct at 1e-11
  EXPECT_LT(worst_mid, 1e-5);   // cubic Hermite in s with exact derivatives, 13 gap nodes
}

// Off the nodes (r = 1.04, u* = 20.8, theta = 0): the lookup's Lagrange interpolation in log u*,
// log r and theta adds its error; the force stays within the coarse test table's bound.
TEST(WetTwoSpheres, ForceEqualsDirectSolveBetweenNodes) {
  const double R1 = 12.5e-6, R2 = 13.0e-6;
  TwoSpheres t(R1, R2, wet_test::kUc);
  t.at_gap(-1e-3 * R1);
  ASSERT_TRUE(t.bridged());
  const double dr = t.bridge()->rupture_gap_m();
  tablegen::BridgeFamily fam({R2 / R1, 0.0, wet_test::kUc * R2 / wet_test::kGamma});
  EXPECT_NEAR(dr, fam.rupture_gap() * R2, 1e-4 * dr);
  double worst = 0.0;
  for (double f : {0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    t.at_gap(f * dr);
    const double F = direct_force_n(R1, R2, wet_test::kUc, f * dr);
    worst = std::max(worst, std::abs(-t.fx1() - F) / F);
  }
  std::printf("two spheres r = 1.04, u* = 20.8: worst |F - F_direct|/F_direct %.3g\n", worst);
  EXPECT_LT(worst, 1e-4);  // the lookup's F* bound (tables/water_glass.toml); the coarse test table meets it here
}

TEST(WetTwoSpheres, RuptureExactlyAtDruptAndNoReformingUntilContact) {
  const double R1 = 12.5e-6, R2 = 13.0e-6;
  TwoSpheres t(R1, R2, wet_test::kUc);
  t.at_gap(1e-3 * R1);  // apart: no bridge forms at a distance
  EXPECT_FALSE(t.bridged());
  EXPECT_EQ(t.fx1(), 0.0);
  t.at_gap(-1e-4 * R1);  // contact: forms
  ASSERT_TRUE(t.bridged());
  const double dr = t.bridge()->rupture_gap_m();
  t.at_gap(dr * (1.0 - 1e-9));
  EXPECT_TRUE(t.bridged());
  EXPECT_LT(t.fx1(), 0.0);  // attractive, no fade before rupture
  const double f_last = -t.fx1();
  t.at_gap(dr * (1.0 + 1e-9));
  EXPECT_FALSE(t.bridged());
  EXPECT_EQ(t.fx1(), 0.0);
  // the force just before rupture is the fold bridge's (direct solve at the rupture gap)
  tablegen::BridgeFamily fam({R2 / R1, 0.0, wet_test::kUc * R2 / wet_test::kGamma});
  const double F_fold = 2.0 * kPi * wet_test::kGamma * R2 * fam.rupture_bridge().force;
  EXPECT_NEAR(f_last, F_fold, 1e-3 * F_fold);
  // hysteresis: back within the rupture distance, still no bridge
  for (double f : {0.9, 0.5, 0.1, 0.0}) {
    t.at_gap(f * dr, f == 0.5);
    EXPECT_FALSE(t.bridged()) << f;
    EXPECT_EQ(t.fx1(), 0.0) << f;
  }
  t.at_gap(-1e-6 * R1);  // contact again: re-forms
  EXPECT_TRUE(t.bridged());
}

// While the spheres overlap the bridge is the contact bridge (gap 0); the linear contact spring
// k_n delta acts on top of it.
TEST(WetTwoSpheres, OverlapEvaluatedAtContact) {
  const double R1 = 12.5e-6, R2 = 13.0e-6;
  TwoSpheres t(R1, R2, wet_test::kUc);
  t.at_gap(-1e-4 * R1);
  ASSERT_TRUE(t.bridged());
  const double F0 = t.bridge()->force_newton(0.0);
  const double kn = LinearNormal::stiffness_of(t.eng.par.young, R1, R2);
  for (double ov : {1e-6, 1e-4, 1e-3}) {
    const double delta = ov * R1;
    t.at_gap(-delta);
    EXPECT_NEAR(t.fx1(), kn * delta - F0, 1e-9 * (kn * delta + F0)) << ov;
  }
  const double Fd = direct_force_n(R1, R2, wet_test::kUc, 0.0);
  EXPECT_NEAR(F0, Fd, 1e-3 * Fd);
}

// The bridge (its PairBridge) lives in the pair list and is carried over by pair identity when
// the Verlet list is rebuilt, like the shear history.
TEST(WetTwoSpheres, BridgeSurvivesListRebuilds) {
  const double R1 = 12.5e-6, R2 = 13.0e-6;
  TwoSpheres t(R1, R2, wet_test::kUc);
  t.at_gap(-1e-4 * R1);
  const double dr = t.bridge()->rupture_gap_m();
  t.at_gap(0.6 * dr);
  const double f0 = t.fx1();
  const auto builds = t.eng.n_rebuilds;
  t.at_gap(0.6 * dr, true);
  EXPECT_GT(t.eng.n_rebuilds, builds);
  EXPECT_TRUE(t.bridged());
  EXPECT_EQ(t.fx1(), f0);
  // the neighbour range covers the largest rupture distance of the scene
  EXPECT_GE(t.eng.interaction_gap(), dr);
  EXPECT_EQ(t.eng.interaction_gap(), t.wet->max_rupture_gap_m());
}

// The kernel's BridgeHot (hot scalars copied out of the PairBridge, for prefetching) evaluates
// the same formula as PairBridge::force_newton: bitwise the same force at every gap.
TEST(WetTwoSpheres, KernelHotStateEqualsPairBridge) {
  const double R1 = 12.5e-6, R2 = 13.0e-6;
  TwoSpheres t(R1, R2, wet_test::kUc);
  t.at_gap(-1e-4 * R1);
  const PairBridge& b = *t.bridge();
  BridgeHot h = BridgeHot::of(b);
  const double dr = b.rupture_gap_m();
  EXPECT_EQ(h.rupture_gap_m, dr);
  for (int k = -5; k <= 1000; ++k) {
    const double D = dr * k / 1000.0;
    EXPECT_EQ(h.force(D), b.force_newton(D)) << D;
    EXPECT_EQ(h.ruptured(D), b.ruptured(D)) << D;
  }
}
