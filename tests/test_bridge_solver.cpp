// The single-bridge solver (tablegen/bridge_solver.hpp) against independent references:
// tests/reference_meridian.hpp (closed-form rho(psi), adaptive Gauss-Kronrod), the exact catenoid
// at u* = 0, the exact identity of docs/bridge-math.md (section 4), and finite differences of the reference.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <numbers>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "common/input_error.hpp"
#include "tablegen/bridge_solver.hpp"
#include "tablegen/meridian_integrator.hpp"
#include "tests/reference_meridian.hpp"

namespace {

using munsat::tablegen::BridgeParameters;
using munsat::tablegen::BridgeSolution;
using munsat::tablegen::BridgeSolver;
using munsat::tablegen::SolverAccuracy;
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

double relative(double value, double reference, double scale = 0.0) {
  return std::fabs(value - reference) / std::max(std::fabs(reference), scale);
}

// Largest relative deviation of one solve from the reference at the same delta1 (gap relative to the
// axial length L, since d* passes through 0 at contact; tensor components relative to the tensor).
double worst_deviation(const BridgeSolution& s, const munsat::reference::ReferenceBridge& q) {
  const auto& b = s.properties;
  auto tensor = [](const munsat::AxialTensor& t, const std::array<double, 2>& ref) {
    const double scale = std::max(std::fabs(ref[0]), std::fabs(ref[1]));
    return std::max(relative(t.axial, ref[0], scale), relative(t.transverse, ref[1], scale));
  };
  return std::max({relative(b.gap, q.gap, s.axial_length), relative(b.volume, q.volume),
                   relative(b.force, q.force), relative(b.delta2_deg * deg, q.delta2), relative(b.area, q.area),
                   relative(b.energy, q.energy, b.area), tensor(b.mu_Vw, q.mu_Vw), tensor(b.mu_Ssw, q.mu_Ssw),
                   tensor(b.mu_Saw, q.mu_Saw), tensor(b.mu_Gamma, q.mu_Gamma)});
}

const std::vector<std::tuple<double, double, double>> kSpread = {
    {1.0, 0.0, 0.0},    {1.0, 30.0, 0.5},  {1.5, 10.0, 5.0},  {2.0, 60.0, 50.0},
    {4.0, 20.0, 500.0}, {10.0, 0.0, 1.0},  {10.0, 45.0, 5000.0}, {7.0, 60.0, 0.5}};

TEST(BridgeSolver, AgreesWithIndependentReferenceAtDefaultTolerance) {
  double worst = 0.0;
  for (auto [r, theta, ustar] : kSpread) {
    const BridgeSolver solver({r, theta, ustar});
    const munsat::reference::ReferenceFamily ref(r, theta, ustar);
    for (double fraction : {0.05, 0.2, 0.4, 0.6}) {
      const double d1 = fraction * solver.max_delta1();
      const double e = worst_deviation(solver.solve(d1), ref.at_delta1(d1));
      EXPECT_LT(e, 1e-8) << "r " << r << " theta " << theta << " u* " << ustar << " delta1 " << d1 / deg;
      worst = std::max(worst, e);
    }
  }
  RecordProperty("worst_relative_deviation", std::to_string(worst));
}

TEST(BridgeSolver, ConvergesUnderToleranceRefinement) {
  for (auto [r, theta, ustar] : {std::tuple{1.0, 0.0, 0.0}, {3.0, 40.0, 20.0}, {10.0, 10.0, 2000.0}}) {
    const munsat::reference::ReferenceFamily ref(r, theta, ustar);
    std::vector<double> errors;
    for (double tol : {1e-6, 1e-8, 1e-10, 1e-12}) {
      const BridgeSolver solver({r, theta, ustar}, {tol});
      double worst = 0.0;
      for (double fraction : {0.1, 0.3, 0.5}) {
        const double d1 = fraction * solver.max_delta1();
        worst = std::max(worst, worst_deviation(solver.solve(d1), ref.at_delta1(d1)));
      }
      errors.push_back(worst);
    }
    for (std::size_t k = 1; k < errors.size(); ++k) {
      // Each hundredfold tightening gains at least a factor 5 until the reference's own ~1e-13 floor
      // (the global error of the variable-order Adams method scales roughly like the tolerance).
      EXPECT_TRUE(errors[k] < 0.2 * errors[k - 1] || errors[k] < 1e-12)
          << "r " << r << " tolerance step " << k << ": " << errors[k - 1] << " -> " << errors[k];
    }
    EXPECT_LT(errors.back(), 1e-9);
  }
}

TEST(BridgeSolver, ExactIdentityOfTheFourTensors) {
  // u*(mu_Vw + mu_Ssw) + (mu_Saw + mu_Gamma) = [2 pi F* (1/r + 1 + d*), 0] (docs/bridge-math.md, section 4: Eq. 4 = Eq. 5).
  for (auto [r, theta, ustar] : kSpread) {
    for (double tol : {1e-10, 1e-13}) {
      const BridgeSolver solver({r, theta, ustar}, {tol});
      for (double fraction : {0.1, 0.45, 0.8}) {
        const auto b = solver.solve_delta1(fraction * solver.max_delta1());
        const double lever = 2.0 * pi * b.force * (1.0 / r + 1.0 + b.gap);
        const double axial = ustar * (b.mu_Vw.axial + b.mu_Ssw.axial) + b.mu_Saw.axial + b.mu_Gamma.axial;
        const double transverse =
            ustar * (b.mu_Vw.transverse + b.mu_Ssw.transverse) + b.mu_Saw.transverse + b.mu_Gamma.transverse;
        EXPECT_NEAR(std::hypot(axial - lever, transverse) / lever, b.identity_residual, 1e-15);
        EXPECT_LT(b.identity_residual, tol == 1e-13 ? 1e-11 : 1e-8)
            << "r " << r << " theta " << theta << " u* " << ustar << " tol " << tol;
      }
    }
  }
}

// The exact catenoid (u* = 0): rho = a cosh(t/a) with a = F*, tan psi = sinh(t/a), so every
// integral is elementary; delta2 from sin d2 sin(d2 + theta) = F*, i.e. cos(2 d2 + theta) = cos theta - 2F*.
struct Catenoid {
  double gap, volume, area, delta2;
};
Catenoid catenoid(double r, double theta_deg, double d1) {
  const double theta = theta_deg * deg;
  const double a = std::sin(d1) * std::sin(d1 + theta) / r;
  const double d2 = 0.5 * (std::acos(std::cos(theta) - 2.0 * a) - theta);
  const double t0 = a * std::asinh(std::tan(d1 + theta - 0.5 * pi));
  const double t1 = a * std::asinh(std::tan(0.5 * pi - d2 - theta));
  auto primitive = [a](double t) { return 0.5 * t + 0.25 * a * std::sinh(2.0 * t / a); };  // int cosh^2(t/a)
  const double cosh_integral = primitive(t1) - primitive(t0);
  auto cap = [](double R, double d) { return pi / 3 * R * R * R * std::pow(1 - std::cos(d), 2) * (2 + std::cos(d)); };
  return {t1 - t0 - (1 - std::cos(d1)) / r - (1 - std::cos(d2)), pi * a * a * cosh_integral - cap(1 / r, d1) - cap(1, d2),
          2 * pi * a * cosh_integral, d2};
}

TEST(BridgeSolver, ExactCatenoidAtZeroSuction) {
  for (double r : {1.0, 1.5, 4.0, 10.0}) {
    for (double theta : {0.0, 30.0, 60.0}) {
      const BridgeSolver solver({r, theta, 0.0});
      for (double fraction : {0.1, 0.3, 0.5, 0.7}) {
        const double d1 = fraction * solver.max_delta1();
        const BridgeSolution s = solver.solve(d1);
        const Catenoid c = catenoid(r, theta, d1);
        EXPECT_LT(relative(s.properties.gap, c.gap, s.axial_length), 1e-9) << r << " " << theta << " " << fraction;
        EXPECT_LT(relative(s.properties.volume, c.volume), 1e-8) << r << " " << theta << " " << fraction;
        EXPECT_LT(relative(s.properties.area, c.area), 1e-8) << r << " " << theta << " " << fraction;
        EXPECT_LT(relative(s.delta2_rad, c.delta2), 1e-12) << r << " " << theta << " " << fraction;
      }
    }
  }
}

TEST(BridgeSolver, SymmetricBridgeHasEqualFillingAngles) {
  for (double theta : {0.0, 25.0, 60.0}) {
    for (double ustar : {0.0, 3.0, 300.0}) {
      const BridgeSolver solver({1.0, theta, ustar});
      for (double fraction : {0.05, 0.5, 0.95}) {
        const auto b = solver.solve_delta1(fraction * solver.max_delta1());
        EXPECT_NEAR(b.delta2_deg, b.delta1_deg, 1e-12 * b.delta1_deg);
      }
    }
  }
}

TEST(BridgeSolver, AreaIsTraceOfNormalTensorIntegral) {
  // A = nn_ax + 2 nn_tr; the solver integrates A, A - nn_ax and A - nn_tr as separate quadratures.
  for (auto [r, theta, ustar] : kSpread) {
    const BridgeSolver solver({r, theta, ustar});
    for (double fraction : {0.1, 0.5, 0.9}) {
      const BridgeSolution s = solver.solve(fraction * solver.max_delta1());
      EXPECT_LT(relative(s.nn_axial + 2.0 * s.nn_transverse, s.properties.area), 1e-9);
      const auto q = munsat::reference::ReferenceFamily(r, theta, ustar).at_delta1(s.delta1_rad);
      EXPECT_LT(relative(s.nn_axial, q.nn_ax, q.area), 1e-8);
      EXPECT_LT(relative(s.nn_transverse, q.nn_tr, q.area), 1e-8);
    }
  }
}

TEST(BridgeSolver, FamilyDerivativesMatchFiniteDifferencesOfTheReference) {
  for (auto [r, theta, ustar] : kSpread) {
    const BridgeSolver solver({r, theta, ustar}, {1e-12});
    const munsat::reference::ReferenceFamily ref(r, theta, ustar);
    for (double fraction : {0.2, 0.6}) {
      const double d1 = fraction * solver.max_delta1();
      const BridgeSolution s = solver.solve(d1);
      const double h = 1e-4 * d1;  // fourth-order central difference: error ~ h^4, noise ~ 1e-14/h
      auto fd = [&](auto quantity) {
        return (-quantity(ref.at_delta1(d1 + 2 * h)) + 8 * quantity(ref.at_delta1(d1 + h)) -
                8 * quantity(ref.at_delta1(d1 - h)) + quantity(ref.at_delta1(d1 - 2 * h))) / (12 * h);
      };
      const double dgap = fd([](const auto& q) { return q.gap; });
      const double dvolume = fd([](const auto& q) { return q.volume; });
      const double dforce = fd([](const auto& q) { return q.force; });
      EXPECT_NEAR(s.dgap_ddelta1, dgap, 1e-7 * (std::fabs(dgap) + s.axial_length)) << r << " " << theta << " " << ustar;
      EXPECT_NEAR(s.dvolume_ddelta1, dvolume, 1e-7 * (std::fabs(dvolume) + s.properties.volume));
      EXPECT_NEAR(s.dforce_ddelta1, dforce, 1e-7 * std::fabs(dforce));
    }
  }
}

// The integrated profile satisfies the Laplace-Young equation, checked without the integrator's own
// formulas: (z(psi), rho(psi)) at a uniform psi grid (z from CVODES, integrating to each grid point;
// rho from the first integral), the meridian's curvature from the circle through three neighbouring
// points, which must equal cos(psi)/rho + u* (docs/bridge-math.md, section 2: d psi/ds = cos psi/rho + u*) up to a
// discretisation error that shrinks like h^2 under refinement. A wrong dz/dpsi, a wrong rho(psi) or
// a wrong integration fails it (and so does the same profile with z stretched by 1 %).
TEST(BridgeSolver, IntegratedProfileSatisfiesLaplaceYoungByFiniteDifferences) {
  using munsat::tablegen::MeridianIntegrator;
  using munsat::tablegen::MeridianTolerances;
  for (auto [r, theta, ustar] : kSpread) {
    const BridgeSolver solver({r, theta, ustar});
    for (double fraction : {0.2, 0.6}) {
      const double d1 = fraction * solver.max_delta1();
      const BridgeSolution b = solver.solve(d1);
      const double psi0 = d1 + theta * deg - 0.5 * pi, psi1 = 0.5 * pi - b.delta2_rad - theta * deg;
      const double force = b.properties.force;
      MeridianIntegrator integrator;
      MeridianTolerances tol;
      tol.rel_tol = 1e-13;
      tol.integral_scale.fill(b.axial_length);
      // Largest |kappa_fd - cos psi/rho - u*| / (cos psi/rho + u*) over the interior points, with the
      // integrated z multiplied by z_factor (1: the solver's profile).
      auto residual = [&](int intervals, double z_factor) {
        const double h = (psi1 - psi0) / intervals;
        std::vector<double> z(intervals + 1, 0.0), rho(intervals + 1);
        for (int i = 0; i <= intervals; ++i) {
          const double psi = psi0 + i * h;
          rho[i] = MeridianIntegrator::rho_at(psi, force, ustar);
          if (i > 0) z[i] = z_factor * integrator.integrate(psi0, psi, force, ustar, tol).axial_length;
        }
        double worst = 0.0;
        for (int i = 1; i < intervals; ++i) {
          const double ax = z[i] - z[i - 1], ay = rho[i] - rho[i - 1];
          const double bx = z[i + 1] - z[i], by = rho[i + 1] - rho[i];
          const double cx = z[i + 1] - z[i - 1], cy = rho[i + 1] - rho[i - 1];
          const double kappa = 2.0 * (ax * by - ay * bx) / (std::hypot(ax, ay) * std::hypot(bx, by) * std::hypot(cx, cy));
          const double azimuthal = std::cos(psi0 + i * h) / rho[i];
          worst = std::max(worst, std::fabs(kappa - azimuthal - ustar) / (std::fabs(azimuthal) + ustar));
        }
        return worst;
      };
      const double coarse = residual(80, 1.0), fine = residual(160, 1.0);
      std::printf("r %g theta %g u* %g delta1 %.2f: residual %.2e (80 intervals), %.2e (160), %.2e (z x 1.01)\n", r,
                  theta, ustar, d1 / deg, coarse, fine, residual(160, 1.01));
      EXPECT_LT(fine, 2.5e-3) << "r " << r << " theta " << theta << " u* " << ustar << " delta1 " << d1 / deg;
      // ~h^2 (ratio 0.25) down to the three-point formula's rounding floor (~1e-8 at the finest grid).
      EXPECT_TRUE(fine < 0.35 * coarse || fine < 1e-7)
          << "r " << r << " theta " << theta << " u* " << ustar << ": " << coarse << " -> " << fine;
      EXPECT_GT(residual(160, 1.01), 3.0 * fine) << "r " << r << " theta " << theta << " u* " << ustar;
    }
  }
}

TEST(BridgeSolver, AdmissibleFillingAnglesExtendBeyondNinetyMinusTheta) {
  // The meridian stays a graph (psi in (-90, 90) deg) with psi0 < psi1 up to max_delta1.
  const BridgeSolver large_ratio({10.0, 0.0, 0.5});
  EXPECT_GT(large_ratio.max_delta1(), 0.5 * pi);
  const auto b = large_ratio.solve(95.0 * deg);
  const auto q = munsat::reference::ReferenceFamily(10.0, 0.0, 0.5).at_delta1(95.0 * deg);
  EXPECT_LT(worst_deviation(b, q), 1e-8);
  // Symmetric bridges end where psi0 meets psi1 (delta1 + theta -> 90 deg, less the margin).
  const BridgeSolver symmetric({1.0, 20.0, 1.0});
  EXPECT_NEAR(symmetric.max_delta1(), 70.0 * deg, munsat::tablegen::kGraphMarginRad);
  EXPECT_LT(symmetric.max_delta1(), 70.0 * deg);
}

TEST(BridgeSolver, RejectsBadParametersAndFillingAngles) {
  EXPECT_THROW(BridgeSolver({0.5, 0.0, 1.0}), munsat::InputError);
  EXPECT_THROW(BridgeSolver({1.0, 90.0, 1.0}), munsat::InputError);
  EXPECT_THROW(BridgeSolver({1.0, -1.0, 1.0}), munsat::InputError);
  EXPECT_THROW(BridgeSolver({1.0, 0.0, -1.0}), munsat::InputError);
  EXPECT_THROW(BridgeSolver({std::nan(""), 0.0, 1.0}), munsat::InputError);
  const BridgeSolver solver({2.0, 10.0, 1.0});
  EXPECT_THROW(solver.solve(0.0), munsat::InputError);
  EXPECT_THROW(solver.solve(solver.max_delta1() * 1.01), munsat::InputError);
  try {
    solver.solve(-1.0);
  } catch (const munsat::InputError& e) {
    EXPECT_EQ(e.key(), "delta1");
  }
}

// Largest relative difference between two solves of the same bridge (as worst_deviation, plus the
// derivatives along the family).
double worst_difference(const BridgeSolution& s, const BridgeSolution& t, bool with_derivatives = true) {
  const auto& a = s.properties;
  const auto& b = t.properties;
  auto tensor = [](const munsat::AxialTensor& x, const munsat::AxialTensor& y) {
    const double scale = std::max(std::fabs(y.axial), std::fabs(y.transverse));
    return std::max(relative(x.axial, y.axial, scale), relative(x.transverse, y.transverse, scale));
  };
  const double derivatives = with_derivatives ? std::max(relative(s.dgap_ddelta1, t.dgap_ddelta1, 1.0),
                                                         relative(s.dvolume_ddelta1, t.dvolume_ddelta1, std::fabs(b.volume)))
                                              : 0.0;
  return std::max({relative(a.gap, b.gap, t.axial_length), relative(a.volume, b.volume), relative(a.force, b.force),
                   relative(a.delta2_deg, b.delta2_deg), relative(a.area, b.area), relative(a.energy, b.energy, b.area),
                   tensor(a.mu_Vw, b.mu_Vw), tensor(a.mu_Ssw, b.mu_Ssw), tensor(a.mu_Saw, b.mu_Saw),
                   tensor(a.mu_Gamma, b.mu_Gamma), derivatives});
}

// The batched curve (one CVODES integration for a list of filling angles) against single solves and
// the independent reference, at the default tolerance (as AgreesWithIndependentReferenceAtDefaultTolerance).
TEST(BridgeSolverBatch, AgreesWithSingleSolvesAndTheReference) {
  double worst_ref = 0.0, worst_single = 0.0, worst_identity = 0.0;
  for (auto [r, theta, ustar] : kSpread) {
    const BridgeSolver solver({r, theta, ustar});
    const munsat::reference::ReferenceFamily ref(r, theta, ustar);
    std::vector<double> d1s;
    for (double fraction : {0.05, 0.2, 0.4, 0.6, 0.9}) d1s.push_back(fraction * solver.max_delta1());
    const std::vector<BridgeSolution> batch = solver.solve_batch(d1s);
    const std::vector<munsat::BridgeProperties> records = solver.solve_delta1_batch(d1s);
    ASSERT_EQ(batch.size(), d1s.size());
    ASSERT_EQ(records.size(), d1s.size());
    for (std::size_t k = 0; k < d1s.size(); ++k) {
      const double e_ref = worst_deviation(batch[k], ref.at_delta1(d1s[k]));
      const double e_single = worst_difference(batch[k], solver.solve(d1s[k]));
      EXPECT_LT(e_ref, 1e-8) << "r " << r << " theta " << theta << " u* " << ustar << " delta1 " << d1s[k] / deg;
      EXPECT_LT(e_single, 1e-8) << "r " << r << " theta " << theta << " u* " << ustar << " delta1 " << d1s[k] / deg;
      EXPECT_LE(batch[k].properties.identity_residual, 1e-9);
      // The records-only batch (without the two F-derivative integrals: 5 entries per bridge, not 7).
      BridgeSolution record{};
      record.properties = records[k];
      record.axial_length = batch[k].axial_length;
      EXPECT_LT(worst_deviation(record, ref.at_delta1(d1s[k])), 1e-8) << "records-only, r " << r << " u* " << ustar;
      EXPECT_LT(worst_difference(record, batch[k], false), 1e-8) << "records-only vs batch, r " << r << " u* " << ustar;
      EXPECT_LE(records[k].identity_residual, 1e-9);
      EXPECT_EQ(records[k].delta1_deg, d1s[k] / deg);
      worst_ref = std::max(worst_ref, e_ref);
      worst_single = std::max(worst_single, e_single);
      worst_identity = std::max(worst_identity, batch[k].properties.identity_residual);
    }
  }
  RecordProperty("worst_relative_deviation_from_reference", std::to_string(worst_ref));
  RecordProperty("worst_relative_difference_from_single", std::to_string(worst_single));
  RecordProperty("worst_identity_residual", std::to_string(worst_identity));
}

// Tight tolerance, and a looser one: per bridge the batch's error is not worse than a single solve's
// by more than a small factor (its error test is the single solve's, applied to every bridge; the
// common step is the one the hardest bridge needs).
TEST(BridgeSolverBatch, PerBridgeErrorIsControlledAsInASingleSolve) {
  for (double tol : {1e-6, 1e-9, 1e-12}) {
    for (auto [r, theta, ustar] : {std::tuple{1.0, 0.0, 1.0}, {5.0, 60.0, 1.0}, {2.0, 0.0, 1000.0}}) {
      const BridgeSolver solver({r, theta, ustar}, {tol});
      const munsat::reference::ReferenceFamily ref(r, theta, ustar);
      std::vector<double> d1s;
      for (double fraction : {0.1, 0.3, 0.5}) d1s.push_back(fraction * solver.max_delta1());
      const auto batch = solver.solve_batch(d1s);
      const auto records = solver.solve_delta1_batch(d1s);
      for (std::size_t k = 0; k < d1s.size(); ++k) {
        const BridgeSolution single = solver.solve(d1s[k]);
        const double e_batch = worst_deviation(batch[k], ref.at_delta1(d1s[k]));
        const double e_single = worst_deviation(single, ref.at_delta1(d1s[k]));
        EXPECT_LT(e_batch, std::max(3.0 * e_single, 1e-12)) << "tol " << tol << " r " << r << " u* " << ustar;
        BridgeSolution record{};
        record.properties = records[k];
        record.axial_length = single.axial_length;
        const double e_record = worst_deviation(record, ref.at_delta1(d1s[k]));
        EXPECT_LT(e_record, std::max(3.0 * e_single, 1e-12)) << "records-only, tol " << tol << " r " << r << " u* " << ustar;
      }
    }
  }
}

TEST(BridgeSolverBatch, BatchOfOneIsTheSingleSolve) {
  for (auto [r, theta, ustar] : kSpread) {
    const BridgeSolver solver({r, theta, ustar});
    for (double fraction : {0.1, 0.5, 0.9}) {
      const double d1 = fraction * solver.max_delta1();
      const std::vector<double> one{d1};
      const auto batch = solver.solve_batch(one);
      ASSERT_EQ(batch.size(), 1u);
      const BridgeSolution single = solver.solve(d1);
      // Same method and error test; only psi -> t = (psi - psi0)/(psi1 - psi0) and the quadratures as
      // states differ, at rounding level, which can flip a step decision: they agree to within the
      // integration error (~1e-10 at the default rel_tol 1e-11), not bitwise.
      EXPECT_LT(worst_difference(batch[0], single), 1e-9) << "r " << r << " theta " << theta << " u* " << ustar;
      EXPECT_EQ(batch[0].properties.force, single.properties.force);
      EXPECT_EQ(batch[0].delta2_rad, single.delta2_rad);
    }
  }
}

TEST(BridgeSolverBatch, RejectsABadFillingAngleNamingIt) {
  const BridgeSolver solver({2.0, 10.0, 1.0});
  EXPECT_TRUE(solver.solve_batch(std::vector<double>{}).empty());
  const long before = solver.solve_count();
  for (double bad : {-0.1, 0.0, solver.max_delta1() * 1.01, std::nan("")}) {
    const std::vector<double> d1s{0.2, 0.3, bad, 0.4};
    try {
      solver.solve_delta1_batch(d1s);
      ADD_FAILURE() << "no InputError for delta1 " << bad;
    } catch (const munsat::InputError& e) {
      EXPECT_EQ(e.key(), "delta1");
      EXPECT_EQ(e.value(), fmt::format("{}", bad / deg));
      EXPECT_NE(std::string(e.what()).find("entry 2 of 4"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(solver.solve_count(), before);  // rejected before any integration
}

TEST(BridgeSolver, LazyAdmissibilityCheckAgreesWithTheLargestFillingAngle) {
  // A fresh solver checks a filling angle below 90 deg - theta/2 with one evaluation of the graph
  // condition (max_delta1 not located); it must accept and reject exactly as max_delta1 says, both
  // where max_delta1 lies below 90 deg - theta/2 (r = 1, theta = 60: ~30 deg) and beyond it.
  for (auto [r, theta, ustar] : {std::tuple{1.0, 60.0, 1.0}, std::tuple{1.0, 20.0, 100.0}, std::tuple{2.0, 0.0, 1.0},
                                 std::tuple{1.5, 45.0, 10.0}, std::tuple{10.0, 0.0, 0.5}, std::tuple{3.0, 60.0, 5000.0}}) {
    const double d1_max = BridgeSolver({r, theta, ustar}).max_delta1();
    for (double fraction : {0.5, 0.99, 0.999999, 1.000001, 1.01, 1.2}) {
      const double d1 = fraction * d1_max;
      if (d1 >= pi - theta * deg) continue;
      const BridgeSolver fresh({r, theta, ustar});
      const std::vector<double> one{d1};
      if (fraction < 1.0) {
        EXPECT_NO_THROW(fresh.solve_delta1_batch(one)) << r << " " << theta << " " << ustar << " " << fraction;
        EXPECT_NO_THROW(BridgeSolver({r, theta, ustar}).solve(d1));
      } else {
        EXPECT_THROW(fresh.solve_delta1_batch(one), munsat::InputError) << r << " " << theta << " " << ustar << " " << fraction;
        EXPECT_THROW(BridgeSolver({r, theta, ustar}).solve(d1), munsat::InputError);
      }
    }
  }
}

TEST(BridgeSolver, RecycledWorkspaceGivesBitwiseTheSameResults) {
  // A destroyed solver's CVODES memory is recycled by the next solver of the thread; every solve
  // re-initialises it, so a solver on recycled memory (that solved other curves before) must give
  // bitwise the results of one on new memory.
  const BridgeParameters p{2.5, 25.0, 30.0}, other{1.0, 0.0, 1.0};
  const std::vector<double> d1s{0.1, 0.3, 0.5};
  std::vector<BridgeSolution> fresh_batch, recycled_batch;
  BridgeSolution fresh_single, recycled_single;
  {
    std::vector<BridgeSolver> hold;  // empty this thread's pool (it keeps at most 8)
    for (int k = 0; k < 12; ++k) hold.emplace_back(other);
    const BridgeSolver fresh(p);  // new memory
    fresh_batch = fresh.solve_batch(d1s);
    fresh_single = fresh.solve(0.4);
  }
  {
    const BridgeSolver before(other, SolverAccuracy{1e-4});  // the memory solves other bridges first
    before.solve_batch(std::vector<double>{0.2, 0.25, 0.3});
    before.solve(0.2);
  }
  const BridgeSolver recycled(p);
  recycled_batch = recycled.solve_batch(d1s);
  recycled_single = recycled.solve(0.4);
  ASSERT_EQ(fresh_batch.size(), recycled_batch.size());
  auto same = [](const BridgeSolution& a, const BridgeSolution& b) {
    EXPECT_EQ(a.properties.gap, b.properties.gap);
    EXPECT_EQ(a.properties.volume, b.properties.volume);
    EXPECT_EQ(a.properties.force, b.properties.force);
    EXPECT_EQ(a.properties.area, b.properties.area);
    EXPECT_EQ(a.properties.mu_Saw.axial, b.properties.mu_Saw.axial);
    EXPECT_EQ(a.properties.mu_Saw.transverse, b.properties.mu_Saw.transverse);
    EXPECT_EQ(a.dgap_ddelta1, b.dgap_ddelta1);
    EXPECT_EQ(a.steps, b.steps);
  };
  for (std::size_t k = 0; k < d1s.size(); ++k) same(fresh_batch[k], recycled_batch[k]);
  same(fresh_single, recycled_single);
}

TEST(BridgeSolver, OneSolverPerThreadGivesTheSameResults) {
  const BridgeParameters p{3.0, 20.0, 40.0};
  std::vector<double> d1s;
  for (int k = 1; k <= 20; ++k) d1s.push_back(0.04 * k);
  std::vector<double> sequential, threaded_a(d1s.size()), threaded_b(d1s.size());
  {
    const BridgeSolver solver(p);
    for (double d1 : d1s) sequential.push_back(solver.solve_delta1(d1).volume);
  }
  auto work = [&](std::vector<double>& out) {
    const BridgeSolver solver(p);
    for (std::size_t k = 0; k < d1s.size(); ++k) out[k] = solver.solve_delta1(d1s[k]).volume;
  };
  std::thread a(work, std::ref(threaded_a)), b(work, std::ref(threaded_b));
  a.join();
  b.join();
  EXPECT_EQ(sequential, threaded_a);
  EXPECT_EQ(sequential, threaded_b);
}

}  // namespace

namespace {

// Cost report (not a pass/fail criterion beyond a loose sanity bound): CPU microseconds per solve at
// each tolerance over stable-branch filling angles spread across the default table's range
// (r in [1, 10], theta in [0, 60] deg, u* in [1, 5000]).
// Run: tests/test_bridge_solver --gtest_filter=BridgeSolverCost.*
TEST(BridgeSolverCost, MicrosecondsPerSolve) {
  std::vector<std::tuple<double, double, double, double>> cases;  // r, theta, u*, delta1
  for (double r : {1.0, 2.0, 5.0, 10.0})
    for (double theta : {0.0, 30.0, 60.0})
      for (double ustar : {1.0, 30.0, 1000.0, 5000.0}) {
        const BridgeSolver probe({r, theta, ustar});
        for (double fraction : {0.3, 0.5, 0.7}) cases.emplace_back(r, theta, ustar, fraction * probe.max_delta1());
      }
  for (double tol : {1e-6, 1e-8, 1e-10, 1e-11, 1e-12}) {
    double cpu_seconds = 0.0;
    long solves = 0, steps = 0;
    for (auto [r, theta, ustar, d1] : cases) {
      const BridgeSolver solver({r, theta, ustar}, {tol});
      timespec start{}, stop{};
      clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &start);
      constexpr int kRepeat = 20;
      for (int k = 0; k < kRepeat; ++k) steps += solver.solve(d1 * (1.0 + 1e-9 * k)).steps;
      clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &stop);
      cpu_seconds += double(stop.tv_sec - start.tv_sec) + 1e-9 * double(stop.tv_nsec - start.tv_nsec);
      solves += kRepeat;
    }
    const double us = 1e6 * cpu_seconds / double(solves);
    std::printf("rel_tol %.0e: %.1f us per solve (CPU), %.1f CVODES steps per solve\n", tol, us,
                double(steps) / double(solves));
    RecordProperty("us_per_solve_" + std::to_string(tol), std::to_string(us));
    EXPECT_LT(us, 5000.0);
  }
}

}  // namespace
