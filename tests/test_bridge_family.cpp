// The family at fixed (r, theta, u*) (tablegen/bridge_family.hpp): rupture (the fold), the stable
// branch, the bridge at a gap, against independent references (tests/reference_meridian.hpp, the exact
// catenoid at u* = 0, YADE's published rupture distances, the small-bridge limit, dE*/dd* = 2 pi F*).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <tuple>
#include <vector>

#include "tablegen/bridge_family.hpp"
#include "tests/reference_meridian.hpp"

namespace {

using munsat::tablegen::BridgeFamily;
using munsat::tablegen::BridgeSolution;
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

double relative(double value, double reference, double scale = 0.0) {
  return std::fabs(value - reference) / std::max(std::fabs(reference), scale);
}

TEST(BridgeFamily, YadeRuptureDistancesAtZeroSuction) {
  // docs/bridge-math.md, section 6: d_rupt = 0.3995, 0.3241, 0.2772, 0.1615 for r = 1, 1.5, 2, 5 (u* = 0, theta = 0),
  // printed to 4 digits. The exact catenoid (ExactCatenoidRupture below) gives 0.399357 for r = 1, so
  // these published values sit ~1.5e-4 above the exact ones (YADE's finite-difference discretisation):
  // 4 digits plus that offset is what they can honestly test.
  const std::vector<std::pair<double, double>> yade = {{1.0, 0.3995}, {1.5, 0.3241}, {2.0, 0.2772}, {5.0, 0.1615}};
  for (auto [r, d_rupt] : yade) {
    const BridgeFamily family({r, 0.0, 0.0});
    EXPECT_NEAR(family.rupture_gap(), d_rupt, 2e-4) << "r = " << r;
  }
}

TEST(BridgeFamily, ExactCatenoidRupture) {
  // u* = 0, theta = 0, r = 1: rho = a cosh(t/a), a = sin^2 delta, so
  // d*(delta) = 2 sin^2(delta) acosh(1/sin delta) - 2 (1 - cos delta); maximised by golden section.
  auto gap = [](double d) { return 2 * std::sin(d) * std::sin(d) * std::acosh(1 / std::sin(d)) - 2 * (1 - std::cos(d)); };
  double a = 0.1, b = 1.4;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 200; ++it) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    (gap(c) > gap(d) ? b : a) = (gap(c) > gap(d) ? d : c);
  }
  const BridgeFamily family({1.0, 0.0, 0.0});
  EXPECT_NEAR(family.rupture_gap(), gap(0.5 * (a + b)), 1e-10);
  EXPECT_NEAR(family.rupture_delta1(), 0.5 * (a + b), 1e-6);  // golden section: ~sqrt(eps) in delta
}

const std::vector<std::tuple<double, double, double>> kSpread = {
    {1.0, 0.0, 0.5},   {1.0, 60.0, 5000.0}, {1.5, 30.0, 2.0},  {2.5, 10.0, 80.0}, {4.0, 45.0, 0.5},
    {6.0, 0.0, 1000.0}, {10.0, 0.0, 0.5},   {10.0, 60.0, 20.0}, {10.0, 25.0, 5000.0}};

TEST(BridgeFamily, RuptureAgreesWithGoldenSectionReference) {
  for (auto [r, theta, ustar] : kSpread) {
    const BridgeFamily family({r, theta, ustar});
    const munsat::reference::ReferenceFamily ref(r, theta, ustar);
    const double d1_ref = ref.rupture_delta1(family.solver().max_delta1());
    EXPECT_LT(relative(family.rupture_gap(), ref.gap_at(d1_ref)), 1e-9) << r << " " << theta << " " << ustar;
    EXPECT_NEAR(family.rupture_delta1(), d1_ref, 1e-6);
    const auto fold = family.rupture_bridge();
    EXPECT_EQ(fold.gap, family.rupture_gap());
    EXPECT_EQ(fold.rupture_gap, family.rupture_gap());
  }
}

// The Done-when criterion: relative 1e-8 in d*, V*, F*, delta2 and every tensor component on the
// stable branch from contact up to 0.5 % short of rupture, at the default tolerance, against the
// reference's own fold and bisection on its own d*(delta1).
TEST(BridgeFamily, StableBranchAgreesWithReferenceAtGivenGaps) {
  auto cases = kSpread;
  for (double r : {1.0, 1.5, 2.5, 4.0, 7.0, 10.0})
    for (double theta : {0.0, 30.0, 60.0})
      for (double ustar : {0.5, 7.0, 150.0, 5000.0}) cases.emplace_back(r, theta, ustar);
  double worst = 0.0, worst_identity = 0.0;
  int bridges = 0;
  for (auto [r, theta, ustar] : cases) {
    const BridgeFamily family({r, theta, ustar});
    const munsat::reference::ReferenceFamily ref(r, theta, ustar);
    const double d1_rupt_ref = ref.rupture_delta1(family.solver().max_delta1());
    ASSERT_TRUE(family.reaches_contact());
    for (double fraction : {0.0, 0.25, 0.5, 0.75, 0.9, 0.99, 0.995}) {
      const double gap = fraction * family.rupture_gap();
      const auto bridge = family.stable_at_gap(gap);
      ASSERT_TRUE(bridge.has_value()) << r << " " << theta << " " << ustar << " gap " << gap;
      const double d1_ref = ref.stable_delta1_at_gap(gap, d1_rupt_ref, family.solver().max_delta1());
      const auto q = ref.at_delta1(d1_ref);
      auto tensor = [](const munsat::AxialTensor& t, const std::array<double, 2>& e) {
        const double scale = std::max(std::fabs(e[0]), std::fabs(e[1]));
        return std::max(relative(t.axial, e[0], scale), relative(t.transverse, e[1], scale));
      };
      const double e = std::max({relative(bridge->gap, gap, family.rupture_gap()), relative(bridge->volume, q.volume),
                                 relative(bridge->force, q.force), relative(bridge->delta1_deg * deg, q.delta1),
                                 relative(bridge->delta2_deg * deg, q.delta2), relative(bridge->energy, q.energy, q.area),
                                 tensor(bridge->mu_Vw, q.mu_Vw), tensor(bridge->mu_Ssw, q.mu_Ssw),
                                 tensor(bridge->mu_Saw, q.mu_Saw), tensor(bridge->mu_Gamma, q.mu_Gamma)});
      EXPECT_LT(e, 1e-8) << "r " << r << " theta " << theta << " u* " << ustar << " gap/d_rupt " << fraction;
      EXPECT_EQ(bridge->rupture_gap, family.rupture_gap());
      EXPECT_LT(bridge->identity_residual, 1e-8);
      worst = std::max(worst, e);
      worst_identity = std::max(worst_identity, bridge->identity_residual);
      ++bridges;
    }
  }
  std::printf("%d stable bridges at given gaps: worst relative deviation %.2e, worst identity residual %.2e\n",
              bridges, worst, worst_identity);
  RecordProperty("worst_relative_deviation", std::to_string(worst));
}

TEST(BridgeFamily, StableBranchHasTheLargerVolume) {
  for (auto [r, theta, ustar] : kSpread) {
    const BridgeFamily family({r, theta, ustar});
    const double rupture_volume = family.rupture_bridge().volume;
    for (double fraction : {0.2, 0.6, 0.99}) {
      const auto stable = family.stable_at_gap(fraction * family.rupture_gap());
      ASSERT_TRUE(stable);
      EXPECT_GE(stable->volume, rupture_volume);
      EXPECT_GE(stable->delta1_deg * deg, family.rupture_delta1());
    }
  }
}

TEST(BridgeFamily, EnergyDerivativeIsTheForce) {
  // dE*/dd* = 2 pi F* along the stable branch: central differences with step refinement.
  for (auto [r, theta, ustar] : {std::tuple{1.0, 0.0, 0.5}, {3.0, 30.0, 10.0}, {10.0, 50.0, 300.0}}) {
    const BridgeFamily family({r, theta, ustar}, {1e-13});
    for (double fraction : {0.25, 0.6}) {
      const double gap = fraction * family.rupture_gap();
      const double expected = 2 * pi * family.stable_at_gap(gap)->force;
      double previous_error = 1e300;
      for (double h : {4e-2, 1e-2, 2.5e-3}) {
        const double step = h * family.rupture_gap();
        const double slope = (family.stable_at_gap(gap + step)->energy - family.stable_at_gap(gap - step)->energy) / (2 * step);
        const double error = std::fabs(slope - expected) / expected;
        EXPECT_LT(error, previous_error) << r << " " << theta << " " << ustar << " h " << h;
        previous_error = error;
      }
      EXPECT_LT(previous_error, 1e-5) << r << " " << theta << " " << ustar;
    }
  }
}

TEST(BridgeFamily, SymmetricFamilyHasEqualFillingAngles) {
  const BridgeFamily family({1.0, 20.0, 30.0});
  for (double fraction : {0.0, 0.5, 1.0}) {
    const auto b = family.stable_at_gap(fraction * family.rupture_gap());
    ASSERT_TRUE(b);
    EXPECT_NEAR(b->delta2_deg, b->delta1_deg, 1e-12 * b->delta1_deg);
  }
}

TEST(BridgeFamily, SmallBridgeLimitAtContact) {
  // docs/bridge-math.md, section 6: F* = 0.948 at u* = 100, r = 1, theta = 0; F* -> 2 cos(theta)/(1 + r) as u* grows.
  const BridgeFamily reference_case({1.0, 0.0, 100.0});
  EXPECT_NEAR(reference_case.stable_at_gap(0.0)->force, 0.948, 5e-4);
  for (auto [r, theta] : {std::pair{1.0, 0.0}, {1.0, 40.0}, {3.0, 0.0}, {3.0, 40.0}, {10.0, 20.0}}) {
    const double limit = 2 * std::cos(theta * deg) / (1 + r);
    double previous = 1e300;
    for (double ustar : {100.0, 1000.0, 5000.0}) {
      const double error = std::fabs(BridgeFamily({r, theta, ustar}).stable_at_gap(0.0)->force - limit) / limit;
      EXPECT_LT(error, previous) << r << " " << theta << " " << ustar;
      previous = error;
    }
    EXPECT_LT(previous, 0.02) << r << " " << theta;  // Derjaguin limit approached like u*^(-1/2)
  }
}

TEST(BridgeFamily, LargeRatioBranchReachesContactBeyondNinetyMinusTheta) {
  // r = 10, small u*: the stable branch needs delta1 + theta > 90 deg to reach contact.
  for (auto [theta, ustar] : {std::pair{0.0, 0.0}, {0.0, 1.0}, {30.0, 0.5}, {60.0, 0.0}}) {
    const BridgeFamily family({10.0, theta, ustar});
    ASSERT_TRUE(family.reaches_contact()) << theta << " " << ustar;
    EXPECT_EQ(family.min_gap(), 0.0);
    EXPECT_GT(family.branch_end_delta1() + theta * deg, 0.5 * pi) << theta << " " << ustar;
    const auto contact = family.stable_solution_at_gap(0.0);
    ASSERT_TRUE(contact);
    EXPECT_LT(std::fabs(contact->properties.gap), 1e-12);
    const auto q = munsat::reference::ReferenceFamily(10.0, theta, ustar).at_delta1(contact->delta1_rad);
    EXPECT_LT(std::fabs(q.gap), 1e-9);  // the reference agrees that this delta1 touches
    EXPECT_LT(relative(contact->properties.volume, q.volume), 1e-8);
  }
}

TEST(BridgeFamily, NoStableBridgeOutsideTheBranch) {
  const BridgeFamily family({2.0, 20.0, 10.0});
  EXPECT_FALSE(family.stable_at_gap(family.rupture_gap() * (1 + 1e-9)));
  EXPECT_FALSE(family.stable_at_gap(-1e-6));
  EXPECT_FALSE(family.stable_at_gap(std::nan("")));
  const auto at_rupture = family.stable_at_gap(family.rupture_gap());
  ASSERT_TRUE(at_rupture);
  EXPECT_EQ(at_rupture->delta1_deg, family.rupture_bridge().delta1_deg);
}

TEST(BridgeFamily, ZeroSuctionFamilyWorks) {
  for (double r : {1.0, 3.0, 10.0}) {
    const BridgeFamily family({r, 15.0, 0.0});
    EXPECT_GT(family.rupture_gap(), 0.0);
    const auto mid = family.stable_at_gap(0.5 * family.rupture_gap());
    ASSERT_TRUE(mid);
    EXPECT_TRUE(std::isfinite(mid->volume));
    EXPECT_LT(mid->identity_residual, 1e-8);
  }
}

}  // namespace

namespace {

TEST(BridgeFamily, EveryCurveReachesContactWithTheExtendedFillingAngles) {
  // The decision documented in bridge_family.hpp: with delta1 allowed beyond 90 deg - theta no curve
  // ends above contact, from r = 1 to 1000, theta up to 89.5 deg, u* from 0 to 5000.
  for (double r : {1.0, 10.0, 100.0, 1000.0})
    for (double theta : {0.0, 45.0, 89.5})
      for (double ustar : {0.0, 1.0, 100.0, 5000.0}) {
        const munsat::tablegen::BridgeFamily family({r, theta, ustar});
        EXPECT_TRUE(family.reaches_contact()) << r << " " << theta << " " << ustar;
        EXPECT_EQ(family.min_gap(), 0.0);
        EXPECT_GT(family.rupture_gap(), 0.0);
        EXPECT_LE(family.branch_end_delta1(), family.solver().max_delta1());
      }
}

}  // namespace
