// munsat against YADE's finite-difference Laplace-Young script (solveLiqBridge.py).
// The fixture tests/fixtures/yade_solveLiqBridge.json is written by
// bench/yade_reference/make_fixture.py (YADE is not needed here: the test only reads it).
//
// For each fixture bridge (r, theta, u*, delta1 on the stable branch) YADE was run at several
// steps deltaZ; `yade_error_estimate` bounds the error of its finest run under YADE's error
// model (first order plus the overshoot of its stopping test; see bench/yade_reference/README.md):
//     |X_yade - X*| <= |X(h) - X(2h)| + S_X (3 h + b).
// The generator checked that bound against an independent quadrature (largest observed
// |error| / estimate: `worst_actual_over_estimate`, 0.96). We allow kYadeFactor = 1.5 times the
// estimate: the bound is first order in h and linear in the end overshoot, and the 1.5 covers
// the neglected O(h^2) and curvature terms with room; plus munsat's own error, bounded by the
// project's accuracy requirement (1e-8 relative) at rel_tol 1e-12.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "tablegen/bridge_family.hpp"
#include "tablegen/bridge_solver.hpp"

namespace {

using munsat::BridgeProperties;
using munsat::tablegen::BridgeFamily;
using munsat::tablegen::BridgeParameters;
using munsat::tablegen::BridgeSolver;
using munsat::tablegen::SolverAccuracy;
using nlohmann::json;

constexpr double kYadeFactor = 1.5;     // multiple of YADE's error estimate (see above)
constexpr double kMunsatRel = 1e-8;     // munsat's own accuracy requirement (relative)
constexpr double kReferenceTol = 1e-12; // munsat rel_tol used here
constexpr double kDeg = std::numbers::pi / 180.0;

const json& fixture() {
  static const json j = [] {
    std::ifstream in(MUNSAT_SOURCE_DIR "/tests/fixtures/yade_solveLiqBridge.json");
    if (!in) throw std::runtime_error("cannot open tests/fixtures/yade_solveLiqBridge.json");
    return json::parse(in);
  }();
  return j;
}

BridgeParameters parameters(const json& c) {
  BridgeParameters p;
  p.r = c.at("r").get<double>();
  p.theta_deg = c.at("theta_deg").get<double>();
  p.ustar = c.at("ustar").get<double>();
  return p;
}

SolverAccuracy tight() {
  SolverAccuracy a;
  a.rel_tol = kReferenceTol;
  return a;
}

// The quantities YADE reports, read from a munsat bridge (nn = A - mu_Saw component).
json yade_quantities(const BridgeProperties& b) {
  return json{{"gap", b.gap},
              {"volume", b.volume},
              {"force", b.force},
              {"delta2_deg", b.delta2_deg},
              {"energy", b.energy},
              {"nn11", b.area - b.mu_Saw.transverse},
              {"nn33", b.area - b.mu_Saw.axial},
              {"area", b.area}};
}

const char* const kQuantities[] = {"gap", "volume", "force", "delta2_deg", "energy", "nn11", "nn33", "area"};

TEST(YadeFixture, FixtureIsWellFormed) {
  const json& f = fixture();
  ASSERT_GE(f.at("cases").size(), 6u);
  EXPECT_LE(f.at("worst_actual_over_estimate").get<double>(), 1.0)
      << "YADE's error model does not bound its own error against the independent quadrature";
  for (const json& c : f.at("cases")) {
    EXPECT_EQ(c.at("branch").get<std::string>(), "stable");
    EXPECT_GT(c.at("delta1_deg").get<double>(), c.at("rupture_delta1_deg").get<double>());
  }
}

// Same filling angle delta1: every quantity within YADE's error.
TEST(YadeFixture, SolveAtYadeFillingAngleAgreesWithinYadeError) {
  double worst = 0.0, worst_est = 0.0;
  std::string worst_where;
  for (const json& c : fixture().at("cases")) {
    const std::string id = c.at("id").get<std::string>();
    SCOPED_TRACE(id);
    const BridgeSolver solver(parameters(c), tight());
    const BridgeProperties b = solver.solve_delta1(c.at("delta1_deg").get<double>() * kDeg);
    const json ours = yade_quantities(b);
    const json& yade = c.at("yade_finest");
    const json& est = c.at("yade_error_estimate");
    for (const char* q : kQuantities) {
      const double mine = ours.at(q).get<double>(), theirs = yade.at(q).get<double>();
      const double e = est.at(q).get<double>();
      const double tol = kYadeFactor * e + kMunsatRel * std::abs(theirs);
      EXPECT_LE(std::abs(mine - theirs), tol)
          << q << ": munsat " << mine << ", YADE " << theirs << ", YADE error estimate " << e;
      if (e > 0 && q != std::string("force") && q != std::string("delta2_deg"))
        worst_est = std::max(worst_est, std::abs(mine - theirs) / e);
      if (std::abs(mine - theirs) / tol > worst) {
        worst = std::abs(mine - theirs) / tol;
        worst_where = id + " " + q;
      }
    }
  }
  std::cout << "[ yade     ] worst |munsat - YADE| / tolerance = " << worst << " (" << worst_where << "); worst |munsat - YADE| / YADE's estimate (integrals) = " << worst_est << "\n";
  RecordProperty("worst_over_tolerance", std::to_string(worst));
}

// Same gap (YADE's): the stable bridge munsat finds there has YADE's delta1, F*, V*, within YADE's
// gap error propagated along the family (d/d(gap) from the fixture) plus its volume error.
TEST(YadeFixture, StableBridgeAtYadeGapAgreesWithinYadeError) {
  for (const json& c : fixture().at("cases")) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    const BridgeFamily family(parameters(c), tight());
    const json& yade = c.at("yade_finest");
    const json& est = c.at("yade_error_estimate");
    const json& der = c.at("branch_derivatives_per_gap");
    const double gap = yade.at("gap").get<double>();
    const double egap = est.at("gap").get<double>();
    const auto b = family.stable_at_gap(gap);
    ASSERT_TRUE(b.has_value()) << "no stable bridge at YADE's gap " << gap;
    const double d1 = c.at("delta1_deg").get<double>();
    EXPECT_NEAR(b->delta1_deg, d1,
                kYadeFactor * std::abs(der.at("delta1_deg").get<double>()) * egap + kMunsatRel * d1);
    const double f = yade.at("force").get<double>();
    EXPECT_NEAR(b->force, f, kYadeFactor * std::abs(der.at("force").get<double>()) * egap + kMunsatRel * f);
    const double v = yade.at("volume").get<double>();
    EXPECT_NEAR(b->volume, v,
                kYadeFactor * (std::abs(der.at("volume").get<double>()) * egap + est.at("volume").get<double>()) +
                    kMunsatRel * v);
  }
}

// The fixture also carries an independent psi-quadrature of each bridge (scipy, epsrel 1e-13)
// and its rupture distance: munsat must match it to the project's 1e-8.
TEST(YadeFixture, AgreesWithIndependentQuadrature) {
  double worst = 0.0;
  for (const json& c : fixture().at("cases")) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    const BridgeSolver solver(parameters(c), tight());
    const json ours = yade_quantities(solver.solve_delta1(c.at("delta1_deg").get<double>() * kDeg));
    const json& ref = c.at("reference_quadrature");
    for (const char* q : kQuantities) {
      const double x = ref.at(q).get<double>();
      EXPECT_NEAR(ours.at(q).get<double>(), x, kMunsatRel * std::abs(x)) << q;
      worst = std::max(worst, std::abs(ours.at(q).get<double>() - x) / std::abs(x));
    }
    const BridgeFamily family(parameters(c), tight());
    const double rupt = c.at("rupture_gap").get<double>();
    EXPECT_NEAR(family.rupture_gap(), rupt, kMunsatRel * rupt);
    worst = std::max(worst, std::abs(family.rupture_gap() - rupt) / rupt);
  }
  std::cout << "[ yade     ] worst relative |munsat - quadrature| = " << worst << "\n";
}

}  // namespace
