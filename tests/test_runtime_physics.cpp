// Engine physics against independent references: analytic contact time and energy conservation,
// Coulomb limit, periodic images, Love-Weber stress by hand, exact affine motion.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "runtime/engine.hpp"
#include "runtime/runner.hpp"
#include "tests/engine_test_support.hpp"

using namespace munsat::runtime;

namespace {
constexpr double kPi = 3.14159265358979323846;

// An engine with an orthogonal cell of edge lengths c and spheres at physical positions x.
Engine make(const Vec3& c, const std::vector<Vec3>& x, const std::vector<double>& r, double damping = 0.0,
            double friction_deg = 30.0, double dt = 0.0) {
  EngineParams ep;
  ep.density = 2650.0;
  ep.young = 1e8;
  ep.stiffness_ratio = 0.25;
  ep.damping = damping;
  ep.dt_fixed = dt;
  ep.tan_phi = std::tan(friction_deg * kPi / 180.0);
  return munsat::testing::engine_in_cell(ep, c, x, r);
}

using munsat::testing::index_of_id;

double mass(double r) { return 4.0 / 3.0 * kPi * r * r * r * 2650.0; }
}  // namespace

TEST(RuntimePhysics, HeadOnCollisionConservesEnergyAndMatchesContactTime) {
  const double r = 1e-3, v0 = 0.05;
  const double kn = LinearNormal::stiffness_of(1e8, r, r);  // = E r
  const double mstar = mass(r) / 2.0;
  const double tc = kPi * std::sqrt(mstar / kn);
  const double dt = tc / 2000.0;
  Engine e = make(Vec3(0.02, 0.02, 0.02), {Vec3(0.008, 0.01, 0.01), Vec3(0.01005, 0.01, 0.01)}, {r, r}, 0.0, 30.0, dt);
  e.edit_particles().v[0][0] = v0;
  e.edit_particles().v[0][1] = -v0;
  const double ke0 = e.kinetic_energy();
  std::int64_t steps_in_contact = 0;
  bool was = false, done = false;
  for (int s = 0; s < 400000 && !done; ++s) {
    e.advance();
    const bool now = e.sums.n_contacts > 0;
    if (now) ++steps_in_contact;
    if (was && !now) done = true;
    was = now;
  }
  ASSERT_TRUE(done);
  const double t_meas = static_cast<double>(steps_in_contact) * dt;
  EXPECT_NEAR(t_meas, tc, 2.0 * dt);
  const double ke1 = e.kinetic_energy();
  EXPECT_NEAR(ke1, ke0, 1e-5 * ke0);
  // elastic rebound: the velocities are reversed
  const std::size_t a = index_of_id(e, 0), b = index_of_id(e, 1);
  EXPECT_NEAR(e.particles().v[0][a], -v0, 1e-5 * v0);
  EXPECT_NEAR(e.particles().v[0][b], v0, 1e-5 * v0);
}

TEST(RuntimePhysics, SlidingStartsExactlyAtCoulombLimit) {
  // Two spheres overlapping along x; j spins about z: its contact point slides along -y relative
  // to i at speed r_j w, the normal and the overlap stay fixed. |F_s| = k_s r w t until tan(phi) F_n.
  const double r = 1e-3, delta = 2e-6, w = 0.3, phi = 25.0;
  Engine e = make(Vec3(0.02, 0.02, 0.02), {Vec3(0.008, 0.01, 0.01), Vec3(0.008 + 2 * r - delta, 0.01, 0.01)}, {r, r},
                  0.0, phi, 1e-6);
  const std::size_t j = index_of_id(e, 1), i = index_of_id(e, 0);
  e.edit_particles().w[2][j] = w;
  const double kn = LinearNormal::stiffness_of(1e8, r, r);
  const double ks = 0.25 * kn;
  const double fn = kn * delta;
  const double cap = std::tan(phi * kPi / 180.0) * fn;
  const double inc = ks * r * w * e.dt;
  const std::int64_t k_slide = static_cast<std::int64_t>(std::ceil(cap / inc));
  ASSERT_GT(k_slide, 5);
  for (std::int64_t k = 1; k <= k_slide + 5; ++k) {
    e.compute_forces();  // kinematic: positions and spins fixed
    ASSERT_EQ(e.pairs.size(), 1u);
    const double fsn = std::sqrt(e.pairs.fs[0][0] * e.pairs.fs[0][0] + e.pairs.fs[1][0] * e.pairs.fs[1][0] +
                                 e.pairs.fs[2][0] * e.pairs.fs[2][0]);
    const double expect = std::min(static_cast<double>(k) * inc, cap);
    EXPECT_NEAR(fsn, expect, 1e-12 * cap) << "step " << k;
    EXPECT_NEAR(e.pairs.out[0].fn, fn, 1e-9 * fn);
    // the shear force on j opposes its contact point's motion (-y) -> +y, sign by pair order
    const double sgn = e.pairs.j[0] == static_cast<std::int32_t>(j) ? 1.0 : -1.0;
    EXPECT_GT(sgn * e.pairs.fs[1][0], 0.0);
    if (k < k_slide) {
      EXPECT_LT(fsn, cap);
    }
    // torque on j: arm -(r - delta/2) x (towards i) crossed with F_s = +fsn y  ->  -(r - delta/2) fsn z
    EXPECT_NEAR(e.particles().t[2][j], -(r - delta / 2) * fsn, 1e-12 * cap * r);
    EXPECT_NEAR(e.particles().t[2][i], -(r - delta / 2) * fsn, 1e-12 * cap * r);
  }
}

TEST(RuntimePhysics, PairAcrossPeriodicBoundaryInteractsLikeInside) {
  // The same pair (same relative position, velocities, spins) inside the cell and across its
  // boundary, in a sheared triclinic cell deforming with a general velocity gradient.
  const double r = 1e-3;
  Mat3 H;
  H << 0.01, 0.003, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.011;
  Mat3 L;
  L << -2.0, 1.0, 0.0, 0.0, 1.0, 0.5, 0.0, 0.0, 1.0;
  const Vec3 rel(0.0003, 0.0019, 0.0001);  // branch vector, overlap ~ 0.07 mm
  auto run = [&](const Vec3& s_first, std::vector<Vec3>& fhist, std::vector<double>& fsx) {
    Engine e;
    EngineParams ep;
    ep.damping = 0.2;
    e.set_params(ep);
    e.H = H;
    const Vec3 x1 = H * s_first, x2 = x1 + rel;
    Vec3 s2 = H.inverse() * x2;
    for (int d = 0; d < 3; ++d) s2[d] -= std::floor(s2[d]);  // wrap into the cell
    e.edit_particles().add(s_first, r, 2650.0, 0);
    e.edit_particles().add(s2, r * 1.1, 2650.0, 1);
    e.edit_particles().v[0][0] = 0.01; e.edit_particles().v[1][1] = -0.02; e.edit_particles().w[2][0] = 3.0; e.edit_particles().w[0][1] = -2.0;
    e.L = L;
    e.update_dt();
    for (int s = 0; s < 300; ++s) {
      e.advance();
      const std::size_t a = index_of_id(e, 0);
      fhist.push_back(Vec3(e.particles().f[0][a], e.particles().f[1][a], e.particles().f[2][a]));
      fsx.push_back(e.particles().t[0][a] + e.particles().t[1][a] + e.particles().t[2][a]);
    }
  };
  std::vector<Vec3> fa, fb;
  std::vector<double> ta, tb;
  run(Vec3(0.4, 0.4, 0.4), fa, ta);    // both inside
  run(Vec3(0.5, 0.95, 0.97), fb, tb);  // the partner wraps through y (sheared face) and z
  ASSERT_EQ(fa.size(), fb.size());
  double fmax = 0.0;
  for (auto& f : fa) fmax = std::max(fmax, f.norm());
  ASSERT_GT(fmax, 0.0);
  for (std::size_t k = 0; k < fa.size(); ++k) {
    EXPECT_NEAR((fa[k] - fb[k]).norm(), 0.0, 1e-8 * fmax) << "step " << k;
    EXPECT_NEAR(ta[k], tb[k], 1e-8 * fmax * r);
  }
}

TEST(RuntimePhysics, StressEqualsHandComputedLoveWeberSum) {
  // Three spheres, two contacts, one of them across the periodic boundary; one force pass with
  // spins so that shear forces exist. Hand sum: sigma = (1/V) sum (F_n n + F_s) (x) l.
  const Vec3 c(0.006, 0.005, 0.007);
  const std::vector<double> r = {1e-3, 1.2e-3, 0.9e-3};
  const std::vector<Vec3> x = {Vec3(0.0015, 0.0025, 0.0035), Vec3(0.0036, 0.0027, 0.0035), Vec3(0.0057, 0.0024, 0.0036)};
  // contacts: 0-1 (inside, |l| ~ 2.11 mm < 2.2) and 2-0 across x: l = x0 + (6 mm, 0, 0) - x2
  Engine e = make(c, x, r, 0.0, 30.0, 1e-7);
  e.edit_particles().w[2][index_of_id(e, 1)] = 50.0;
  e.edit_particles().w[1][index_of_id(e, 2)] = -40.0;
  e.compute_forces();  // contacts form and take one shear increment from the spins
  const double dt = e.dt;
  const std::vector<std::array<int, 2>> cont = {{0, 1}, {2, 0}};
  const std::vector<Vec3> shift = {Vec3::Zero(), Vec3(c[0], 0, 0)};
  Mat3 hand = Mat3::Zero();
  std::vector<Vec3> w = {Vec3::Zero(), Vec3(0, 0, 50.0), Vec3(0, -40.0, 0)};
  for (std::size_t k = 0; k < cont.size(); ++k) {
    const int a = cont[k][0], b = cont[k][1];
    const Vec3 l = x[b] + shift[k] - x[a];
    const double d = l.norm();
    const Vec3 n = l / d;
    const double kn = 2 * 1e8 * r[a] * r[b] / (r[a] + r[b]);
    const double fn = kn * (r[a] + r[b] - d);
    // shear: one increment -k_s v_t dt, v = -(r_a w_a + r_b w_b) x n, tangential part
    const Vec3 v = -(r[a] * w[a] + r[b] * w[b]).cross(n);
    const Vec3 vt = v - v.dot(n) * n;
    const Vec3 fs = -0.25 * kn * vt * dt;
    ASSERT_LT(fs.norm(), std::tan(30.0 * kPi / 180) * fn);
    hand += (fn * n + fs) * l.transpose();
  }
  hand /= c.prod();
  EXPECT_EQ(e.sums.n_contacts, 2);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(e.sums.sigma(a, b), hand(a, b), 1e-10 * hand.norm()) << a << b;
  double p = 0, q = 0;
  p_q(e.sums.sigma, p, q);
  const double s3 = 0.5 * (hand(1, 1) + hand(2, 2));
  EXPECT_NEAR(p, (hand(0, 0) + 2 * s3) / 3, 1e-10 * hand.norm());
  EXPECT_NEAR(q, hand(0, 0) - s3, 1e-10 * hand.norm());
  EXPECT_GT(p, 0.0);  // compression positive
}

TEST(RuntimePhysics, PureAffineDeformationMovesParticlesWithTheCell) {
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 3; ++c) { x.push_back(Vec3(0.001 + 0.003 * a, 0.0012 + 0.003 * b, 0.0009 + 0.003 * c)); r.push_back(5e-4); }
  Engine e = make(Vec3(0.009, 0.009, 0.009), x, r, 0.2, 30.0, 1e-6);
  Mat3 L;
  L << -30.0, 20.0, 5.0, 0.0, 10.0, -8.0, 4.0, 0.0, 15.0;
  e.L = L;
  const Mat3 H0 = e.H;
  std::vector<Vec3> x0(e.size());
  for (std::size_t k = 0; k < e.size(); ++k) x0[k] = e.position(k);
  Mat3 Hhand = H0;
  const int n = 5000;
  for (int s = 0; s < n; ++s) {
    e.advance();
    Hhand = (Mat3::Identity() + L * 1e-6) * Hhand;
  }
  EXPECT_EQ(e.sums.n_contacts, 0);
  EXPECT_LT((e.H - Hhand).norm(), 1e-14 * Hhand.norm());
  const Mat3 F = Hhand * H0.inverse();
  for (std::size_t k = 0; k < e.size(); ++k) {
    const std::size_t id = static_cast<std::size_t>(e.particles().id[k]);
    Vec3 s(e.particles().s[0][k], e.particles().s[1][k], e.particles().s[2][k]);
    // the list builds may wrap s by whole cells: compare modulo the lattice
    Vec3 d = Hhand.inverse() * (F * x0[id]) - s;
    for (int c = 0; c < 3; ++c) d[c] -= std::round(d[c]);
    EXPECT_LT((Hhand * d).norm(), 1e-13 * 0.01) << k;
    EXPECT_EQ(e.particles().v[0][k], 0.0);
  }
}

TEST(RuntimePhysics, OrientationOfAFreelySpinningSphereFollowsTheExactRotation) {
  // A lone sphere spinning at a constant w (no contact, no torque): with output.orientations its
  // quaternion after time t is the rotation by |w| t about w, q = (cos(|w| t / 2), sin(|w| t / 2) w/|w|).
  // The first-order update turns by 2 atan(|w| dt / 2) per step: N (|w| dt)^3 / 12 short of |w| t.
  // Without the option nothing integrates it: it stays the identity and the motion is the same.
  const double r = 1e-3, dt = 1e-5;
  const Vec3 w(30.0, -60.0, 20.0);  // |w| = 70 rad/s
  const int steps = 10000;           // |w| t = 7 rad
  std::vector<Vec3> finals;
  for (const bool track : {true, false}) {
    EngineParams ep;
    ep.dt_fixed = dt;
    ep.damping = 0.2;  // Cundall damping acts through torques only: none here
    ep.orientations = track;
    Engine e = munsat::testing::engine_in_cell(ep, Vec3(0.02, 0.02, 0.02), {Vec3(0.01, 0.01, 0.01)}, {r});
    for (int d = 0; d < 3; ++d) e.edit_particles().w[d][0] = w[d];
    for (int s = 0; s < steps; ++s) e.advance();
    const double ang = w.norm() * dt * steps, half = 0.5 * ang;
    const Vec3 axis = w.normalized();
    const double exact[4] = {std::cos(half), std::sin(half) * axis[0], std::sin(half) * axis[1],
                             std::sin(half) * axis[2]};
    const double lag = steps * std::pow(w.norm() * dt, 3) / 12.0;  // 2.9e-6 rad
    for (int d = 0; d < 4; ++d) {
      if (track) EXPECT_NEAR(e.particles().q[d][0], exact[d], 2.0 * lag) << "component " << d;
      else EXPECT_EQ(e.particles().q[d][0], d == 0 ? 1.0 : 0.0) << "component " << d;
    }
    if (track) {
      const double norm2 = e.particles().q[0][0] * e.particles().q[0][0] + e.particles().q[1][0] * e.particles().q[1][0] + e.particles().q[2][0] * e.particles().q[2][0] +
                           e.particles().q[3][0] * e.particles().q[3][0];
      EXPECT_NEAR(norm2, 1.0, 1e-12);
    }
    finals.emplace_back(e.particles().w[0][0], e.particles().w[1][0], e.particles().w[2][0]);
  }
  EXPECT_EQ(finals[0], finals[1]);
  EXPECT_EQ(finals[0], w);
}

// A compressed cubic lattice of 64 spheres with a little disorder (spacing 1.96 mm below the
// 2 mm diameter: every neighbour in contact), damping 0.2.
static Engine compressed_lattice() {
  const double r = 1e-3, a = 1.96e-3;
  std::vector<Vec3> x;
  std::vector<double> radii;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) {
        const double jitter = 1e-5 * std::sin(1.0 + i + 3.0 * j + 7.0 * k);
        x.emplace_back((i + 0.5) * a + jitter, (j + 0.5) * a - jitter, (k + 0.5) * a + 0.5 * jitter);
        radii.push_back(r * (1.0 + 0.02 * std::cos(2.0 * i + j + 5.0 * k)));
      }
  return make(Vec3(4 * a, 4 * a, 4 * a), x, radii, 0.2);
}

// Two compressed lattices, one with `flag` on and one with it off, 200 steps with the stress sums
// on and a force pass: the same positions, sums and unbalanced force (bitwise).
static std::array<Engine, 2> stepped_with_and_without(bool Engine::*flag) {
  std::array<Engine, 2> e{compressed_lattice(), compressed_lattice()};
  e[0].*flag = true;
  e[1].*flag = false;
  for (Engine& x : e) {
    x.want_sums = true;
    for (int s = 0; s < 200; ++s) x.advance();
    x.compute_forces();
  }
  EXPECT_GT(e[0].sums.n_contacts, 100);
  EXPECT_EQ(e[0].unbalanced, e[1].unbalanced);
  EXPECT_EQ(e[0].sums.sigma, e[1].sums.sigma);
  for (int d = 0; d < 3; ++d) EXPECT_TRUE(e[0].particles().s[d] == e[1].particles().s[d]) << "positions " << d;
  return e;
}

TEST(RuntimePhysics, ForcesKeptInTheLoadsAreTheParticleForcesOnceMaterialized) {
  // The compressed lattice, stepped with the stress sums on: once writing p.f / p.t in every
  // pass, once leaving the totals in the force pass's loads. The trajectories are bitwise the
  // same and materialize_forces() gives the same p.f / p.t.
  auto [e1, e2] = stepped_with_and_without(&Engine::want_particle_forces);
  e2.materialize_forces();
  for (int d = 0; d < 3; ++d) {
    EXPECT_TRUE(e1.particles().f[d] == e2.particles().f[d]) << "forces " << d;
    EXPECT_TRUE(e1.particles().t[d] == e2.particles().t[d]) << "torques " << d;
  }
  double fmax = 0.0;
  for (int d = 0; d < 3; ++d)
    for (double f : e1.particles().f[d]) fmax = std::max(fmax, std::abs(f));
  EXPECT_GT(fmax, 0.0);
}

TEST(RuntimePhysics, ContactForcesKeptOnlyWhenAskedForSumToTheParticleForces) {
  // The compressed lattice, stepped with the sums on, once keeping each contact's force
  // (Pairs::out) and once not. The trajectories are bitwise the same; the kept contact forces add
  // up, pair by pair with Newton's third law, to every sphere's total force.
  auto [e1, e2] = stepped_with_and_without(&Engine::want_pair_forces);
  const std::size_t n = e1.size();
  std::vector<Vec3> from_pairs(n, Vec3::Zero());
  double fmax = 0.0;
  for (std::size_t k = 0; k < e1.pairs.size(); ++k) {
    if (!e1.pairs.touching[k]) continue;
    const Vec3 f_on_j(e1.pairs.out[k].fx, e1.pairs.out[k].fy, e1.pairs.out[k].fz);
    from_pairs[static_cast<std::size_t>(e1.pairs.j[k])] += f_on_j;
    from_pairs[static_cast<std::size_t>(e1.pairs.i[k])] -= f_on_j;
    fmax = std::max(fmax, f_on_j.norm());
  }
  ASSERT_GT(fmax, 0.0);
  e1.materialize_forces();
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(from_pairs[i][d], e1.particles().f[d][i], 1e-12 * fmax) << "sphere " << i;
}

TEST(RuntimePhysics, RattlersAreRemovedUntilEverySphereLeftHasTwoContacts) {
  // Touching spheres (radii 1 mm, centres 1.99 mm apart: overlaps of 0.5 % of d) in four groups
  // whose mechanical coordination is known by hand: a chain of four (each end has one contact,
  // so the chain goes sphere by sphere), a triangle (every sphere two contacts: kept), a tail of
  // two hanging from one of the triangle's spheres (its last sphere one contact, then the other),
  // and an isolated sphere. Left: the triangle, 3 spheres with 3 contacts.
  const double r = 1e-3, s = 1.99e-3;
  const double h = s * std::sqrt(3.0) / 2.0;
  const Vec3 a(0.010, 0.010, 0.012);
  std::vector<Vec3> x;
  for (int k = 0; k < 4; ++k) x.emplace_back(0.003 + k * s, 0.003, 0.003);  // chain
  x.push_back(a);
  x.push_back(a + Vec3(s, 0.0, 0.0));
  x.push_back(a + Vec3(s / 2.0, h, 0.0));                      // triangle
  x.push_back(a - Vec3(s, 0.0, 0.0));
  x.push_back(a - Vec3(2.0 * s, 0.0, 0.0));                    // tail
  x.emplace_back(0.016, 0.016, 0.003);                         // isolated
  Engine e = make(Vec3(0.02, 0.02, 0.02), x, std::vector<double>(x.size(), r));
  e.compute_forces();
  double z = 0.0, z_mech = 0.0;
  std::int64_t n_contacts = 0, n_rattlers = 0;
  e.coordination(z, z_mech, n_contacts, n_rattlers);
  EXPECT_EQ(n_contacts, 8);  // chain 3, triangle 3, tail 2
  EXPECT_DOUBLE_EQ(z, 2.0 * 8.0 / 10.0);
  EXPECT_EQ(n_rattlers, 7);
  EXPECT_DOUBLE_EQ(z_mech, 2.0);
}
