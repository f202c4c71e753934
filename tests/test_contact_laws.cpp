// The Hertz-Mindlin and rolling-resistance laws against analytic solutions: Hertz's impact
// (contact duration, peak force), the contact stress of one Hertz contact, Mindlin's tangential
// stiffness and the Coulomb cap, an oblique impact in gross sliding (impulse ratio = friction
// coefficient), and the elastic-plastic rolling spring (elastic oscillation, then a constant
// moment mu_r R_r F_n that stops the rolling).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "runtime/engine.hpp"
#include "tests/engine_test_support.hpp"

using namespace munsat::runtime;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kYoung = 1e8, kPoisson = 0.3, kDensity = 2650.0;

EngineParams hertz_mindlin(double friction_deg, double dt, const char* rolling = "none", double mu_r = 0.0) {
  EngineParams ep;
  ep.density = kDensity;
  ep.young = kYoung;
  ep.damping = 0.0;
  ep.dt_fixed = dt;
  ep.tan_phi = std::tan(friction_deg * kPi / 180.0);
  ep.contact.normal = "hertz";
  ep.contact.tangential = "mindlin";
  ep.contact.rolling = rolling;
  ep.contact.values.set("poisson", kPoisson);
  ep.contact.values.set("rolling_friction", mu_r);
  return ep;
}

Engine make(const EngineParams& ep, const std::vector<Vec3>& x, const std::vector<double>& r, double cell = 0.02) {
  return munsat::testing::engine_in_cell(ep, Vec3(cell, cell, cell), x, r);
}

using munsat::testing::index_of_id;

double mass(double r) { return 4.0 / 3.0 * kPi * r * r * r * kDensity; }
double e_star() { return kYoung / (2.0 * (1.0 - kPoisson * kPoisson)); }
double g_star() { return kYoung / (2.0 * (1.0 + kPoisson)) / (2.0 * (2.0 - kPoisson)); }

// Holds sphere k in place (it still turns when free_rotation).
void hold(Engine& e, std::size_t k, bool free_rotation) {
  e.edit_particles().inv_m[k] = 0.0;
  if (!free_rotation) e.edit_particles().inv_I[k] = 0.0;
}
}  // namespace

// Two equal spheres, head on, no damping: Hertz's contact duration
// t_c = (2/5) B(2/5, 1/2) * 2 delta_max / v and peak force 4/3 E* sqrt(R*) delta_max^(3/2), with
// delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) (v the approach speed, m* = m/2, R* = r/2).
TEST(ContactLaws, HertzHeadOnCollisionMatchesContactTimeAndPeakForce) {
  const double r = 1e-3, v0 = 0.05, v = 2.0 * v0;
  const double mstar = mass(r) / 2.0, rstar = r / 2.0;
  const double dmax = std::pow(15.0 * mstar * v * v / (16.0 * e_star() * std::sqrt(rstar)), 0.4);
  const double beta = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  const double tc = 0.4 * beta * 2.0 * dmax / v;
  const double fmax = 4.0 / 3.0 * e_star() * std::sqrt(rstar) * std::pow(dmax, 1.5);
  const double dt = tc / 4000.0;
  Engine e = make(hertz_mindlin(30.0, dt), {Vec3(0.008, 0.01, 0.01), Vec3(0.008 + 2 * r + 2e-7, 0.01, 0.01)}, {r, r});
  e.edit_particles().v[0][0] = v0;
  e.edit_particles().v[0][1] = -v0;
  const double ke0 = e.kinetic_energy();
  std::int64_t steps_in_contact = 0;
  double peak = 0.0;
  bool was = false, done = false;
  for (int s = 0; s < 1000000 && !done; ++s) {
    e.advance();
    const bool now = e.sums.n_contacts > 0;
    if (now) {
      ++steps_in_contact;
      peak = std::max(peak, e.pairs.out[0].fn);
    }
    if (was && !now) done = true;
    was = now;
  }
  ASSERT_TRUE(done);
  const double t_meas = static_cast<double>(steps_in_contact) * dt;
  EXPECT_NEAR(t_meas, tc, 0.01 * tc);
  EXPECT_NEAR(peak, fmax, 0.01 * fmax);
  EXPECT_NEAR(e.kinetic_energy(), ke0, 1e-4 * ke0);  // elastic
  std::printf("Hertz impact: t_c %.6g s (analytic %.6g), F_max %.6g N (analytic %.6g)\n", t_meas, tc, peak, fmax);
}

// Mindlin: at a fixed overlap delta, the contact points sliding past each other by xi give
// |F_s| = 8 G* sqrt(R* delta) xi until the Coulomb cap tan(phi) F_n.
TEST(ContactLaws, MindlinTangentialStiffnessAndCoulombCap) {
  const double r = 1e-3, delta = 2e-6, w = 0.3, phi = 25.0, dt = 1e-6;
  Engine e = make(hertz_mindlin(phi, dt), {Vec3(0.008, 0.01, 0.01), Vec3(0.008 + 2 * r - delta, 0.01, 0.01)}, {r, r});
  const std::size_t j = index_of_id(e, 1);
  e.edit_particles().w[2][j] = w;  // j's contact point moves along -y at r w (fixed positions: forces only)
  const double rstar = r / 2.0;
  const double kt = 8.0 * g_star() * std::sqrt(rstar * delta);
  const double fn = 4.0 / 3.0 * e_star() * std::sqrt(rstar) * std::pow(delta, 1.5);
  const double cap = std::tan(phi * kPi / 180.0) * fn;
  const double inc = kt * r * w * dt;
  const auto k_slide = static_cast<std::int64_t>(std::ceil(cap / inc));
  ASSERT_GT(k_slide, 5);
  for (std::int64_t k = 1; k <= k_slide + 5; ++k) {
    e.compute_forces();
    const Pairs::Out& o = e.pairs.out[0];
    EXPECT_NEAR(o.fn, fn, 1e-9 * fn);
    const double fs = std::hypot(o.fx - o.fn * (e.pairs.nprev[0][0]), o.fy, o.fz);
    EXPECT_NEAR(fs, std::min(static_cast<double>(k) * inc, cap), 1e-9 * cap) << "step " << k;
  }
}

// One Hertz contact of unequal spheres: its contact stress is the closed form sigma = F_n n (x) l / V
// with F_n = 4/3 E* sqrt(R*) delta^(3/2), R* = R1 R2 / (R1 + R2), |l| = R1 + R2 - delta (the
// stress a packing's overlaps give, as LIGGGHTS's pair stress does:
// bench/results/hertz_packing_liggghts.md), every other component zero.
TEST(ContactLaws, HertzContactStressIsTheForceTimesTheBranchVectorOverTheVolume) {
  const double r1 = 1e-3, r2 = 1.5e-3, delta = 3e-6, cell = 0.02;
  Engine e = make(hertz_mindlin(30.0, 1e-6), {Vec3(0.008, 0.01, 0.01), Vec3(0.008 + r1 + r2 - delta, 0.01, 0.01)},
                  {r1, r2}, cell);
  e.compute_forces();
  const double rstar = r1 * r2 / (r1 + r2);
  const double fn = 4.0 / 3.0 * e_star() * std::sqrt(rstar) * std::pow(delta, 1.5);
  const double sxx = fn * (r1 + r2 - delta) / (cell * cell * cell);
  ASSERT_EQ(e.sums.n_contacts, 1);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      EXPECT_NEAR(e.sums.sigma(a, b), a == 0 && b == 0 ? sxx : 0.0, 1e-9 * sxx) << a << b;
}

// Oblique impact in gross sliding: two equal spheres, head on, both spinning about z, so that
// their contact points slide past each other at 2 r w0 throughout the contact. The tangential
// impulse is then tan(phi) times the normal one, whatever the tangential stiffness: each sphere
// leaves with a tangential speed 2 mu v_n and its spin reduced by 5 mu v_n / r (the normal
// impact is elastic, v_n reversed).
TEST(ContactLaws, ObliqueImpactInGrossSlidingTransfersMuTimesTheNormalImpulse) {
  const double r = 1e-3, vn = 0.05, w0 = 1000.0, phi = 30.0, mu = std::tan(phi * kPi / 180.0);
  const double dt = 2e-8;
  Engine e = make(hertz_mindlin(phi, dt), {Vec3(0.008, 0.01, 0.01), Vec3(0.008 + 2 * r + 2e-7, 0.01, 0.01)}, {r, r});
  for (std::int64_t id : {0, 1}) {
    const std::size_t k = index_of_id(e, id);
    e.edit_particles().v[0][k] = id == 0 ? vn : -vn;
    e.edit_particles().w[2][k] = w0;
  }
  bool was = false, done = false;
  for (int s = 0; s < 2000000 && !done; ++s) {
    e.advance();
    const bool now = e.sums.n_contacts > 0;
    done = was && !now;
    was = now;
  }
  ASSERT_TRUE(done);
  for (std::int64_t id : {0, 1}) {
    const std::size_t k = index_of_id(e, id);
    // (the normal turns by about 2e-3 rad while the spheres move sideways: 1 % on v_n as well)
    EXPECT_NEAR(std::abs(e.particles().v[0][k]), vn, 0.01 * vn);
    EXPECT_NEAR(std::abs(e.particles().v[1][k]), 2.0 * mu * vn, 0.01 * 2.0 * mu * vn);
    EXPECT_NEAR(w0 - e.particles().w[2][k], 5.0 * mu * vn / r, 0.01 * 5.0 * mu * vn / r);
  }
}

// Rolling resistance ("epsd"): sphere i, its centre held, turns on a fixed sphere j at a fixed
// overlap, no friction (no shear force). The rolling spring k_r = 2.25 mu_r^2 R_r^2 k_n turns the
// spin harmonically, w = w0 cos(Omega t), Omega^2 = k_r / I, until |M| = k_r w0/Omega sin(Omega t)
// reaches mu_r R_r F_n; then the moment stays at that limit and the spin decreases linearly at
// mu_r R_r F_n / I to zero at t_stop. The moment never exceeds the limit.
TEST(ContactLaws, RollingResistanceStopsTheRollingAsTheModelsSolution) {
  const double r = 1e-3, delta = 2e-6, mu_r = 0.2, w0 = 200.0;
  const double rstar = r / 2.0, rr = r / 2.0;
  const double coef = 4.0 / 3.0 * e_star() * std::sqrt(rstar);
  const double fn = coef * std::pow(delta, 1.5), kn = 1.5 * coef * std::sqrt(delta);
  const double kr = 2.25 * mu_r * mu_r * rr * rr * kn, m_lim = mu_r * rr * fn;
  const double I = 0.4 * mass(r) * r * r, omega = std::sqrt(kr / I);
  ASSERT_GT(kr * w0 / omega, 2.0 * m_lim);  // the spring reaches the limit while rolling
  const double ts = std::asin(m_lim * omega / (kr * w0)) / omega;
  const double ws = w0 * std::cos(omega * ts);
  const double t_stop = ts + I * ws / m_lim;
  const double dt = t_stop / 20000.0;
  Engine e = make(hertz_mindlin(0.0, dt, "epsd", mu_r),
                  {Vec3(0.008, 0.01, 0.01), Vec3(0.008 + 2 * r - delta, 0.01, 0.01)}, {r, r});
  const std::size_t i = index_of_id(e, 0), j = index_of_id(e, 1);
  hold(e, i, true);
  hold(e, j, false);
  e.edit_particles().w[2][i] = w0;
  double t = 0.0, t_zero = -1.0, worst = 0.0;
  for (int s = 0; s < 40000 && t_zero < 0.0; ++s) {
    const double w_before = e.particles().w[2][index_of_id(e, 0)];
    e.advance();
    t += dt;
    const std::size_t ii = index_of_id(e, 0);
    const double m = std::hypot(e.pairs.rolling[0][0], e.pairs.rolling[1][0], e.pairs.rolling[2][0]);
    worst = std::max(worst, m / m_lim);
    const double w_now = e.particles().w[2][ii];
    if (t > 1.2 * ts && t < 0.9 * t_stop) {  // the plastic phase: constant deceleration
      EXPECT_NEAR((w_before - w_now) / dt, m_lim / I, 1e-6 * m_lim / I) << "t " << t;
    }
    if (w_now <= 0.0) t_zero = t;
  }
  ASSERT_GT(t_zero, 0.0);
  EXPECT_NEAR(t_zero, t_stop, 0.01 * t_stop);
  EXPECT_LE(worst, 1.0 + 1e-12);
  // after the stop the spring unloads and the sphere oscillates elastically below the limit
  for (int s = 0; s < 20000; ++s) {
    e.advance();
    const double m = std::hypot(e.pairs.rolling[0][0], e.pairs.rolling[1][0], e.pairs.rolling[2][0]);
    EXPECT_LE(m, m_lim * (1.0 + 1e-12));
  }
  std::printf("rolling: t_stop %.6g s (analytic %.6g), max |M|/M_lim %.15g\n", t_zero, t_stop, worst);
}
