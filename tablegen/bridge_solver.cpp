// The exact single-bridge solver: geometry and bookkeeping around the CVODES meridian
// (docs/bridge-math.md, sections 2-4).
#include "tablegen/bridge_solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "common/bridge_closed_forms.hpp"
#include "common/input_error.hpp"
#include "tablegen/meridian_integrator.hpp"
#include "tablegen/meridian_root_finding.hpp"

namespace munsat::tablegen {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double kDegree = pi / 180.0;

// Volume of a spherical cap of radius R and half-angle d: (pi/3) R^3 (1 - cos d)^2 (2 + cos d).
double cap_volume(double radius, double d) {
  const double om = one_minus_cos(d);
  return pi / 3.0 * radius * radius * radius * om * om * (2.0 + std::cos(d));
}

// First integral on a sphere of radius R at filling angle d (rho = R sin d, psi = 90 - d - theta
// on the larger sphere, psi = d + theta - 90 on the smaller: rho cos psi = R sin d sin(d + theta)).
double force_on_sphere(double radius, double d, double theta, double ustar) {
  const double rho = radius * std::sin(d);
  return rho * std::sin(d + theta) + 0.5 * ustar * rho * rho;
}

std::string number(double v) { return fmt::format("{}", v); }

}  // namespace

void validate(const BridgeParameters& p) {
  if (!(std::isfinite(p.r) && p.r >= 1.0 && p.r <= kMaxRadiusRatio))
    throw InputError("r", number(p.r),
                     fmt::format("allowed 1 <= r <= {:g} (R2/R1, larger over smaller radius; beyond, the smaller "
                                 "sphere's scales fall below the meridian integration's resolution)",
                                 kMaxRadiusRatio));
  if (!(std::isfinite(p.theta_deg) && p.theta_deg >= 0.0 && p.theta_deg <= kMaxThetaDeg))
    throw InputError("theta", number(p.theta_deg),
                     fmt::format("allowed 0 <= theta <= {} (contact angle, degrees; closer to 90, 90 - theta is lost "
                                 "to round-off)",
                                 kMaxThetaDeg));
  if (!(std::isfinite(p.ustar) && p.ustar >= 0.0 && p.ustar <= kMaxUstar))
    throw InputError("ustar", number(p.ustar),
                     fmt::format("allowed 0 <= ustar <= {:g} (u_c R2 / gamma; beyond, the bridge's scales fall below "
                                 "the meridian integration's resolution)",
                                 kMaxUstar));
}

// Everything about one bridge that precedes the meridian integration (explicit in delta1).
struct BridgeSolver::Setup {
  double d1 = 0.0, d2 = 0.0, force = 0.0, psi0 = 0.0, psi1 = 0.0, neck = 0.0;
  double s0[2]{}, s1[2]{}, q0[6]{}, q1[6]{};  // end integrands (tolerances, family derivatives)
  MeridianSegment segment;
};

struct BridgeSolver::Workspace {
  MeridianIntegrator integrator;
  // scratch of the batch solves (reused: no allocation per curve but the returned vector)
  std::vector<Setup> setups;
  std::vector<MeridianSegment> segments;
  std::vector<MeridianIntegrals> integrals;
};

// The CVODES memories and scratch of BridgeSolver objects are recycled through a small per-thread
// pool: building a solver for a new (r, theta, u*) then costs no CVODES allocation (a table builds
// one per curve, a YADE-style caller one per call). Workspaces hold no parameters: every solve
// re-initialises CVODES (CVodeReInit) with its own tolerances and end points.
namespace {
constexpr std::size_t kPoolKeep = 8;  // workspaces kept per thread
}  // namespace

struct BridgeSolver::WorkspacePool {
  std::vector<std::unique_ptr<Workspace>> free;
  ~WorkspacePool();
  static WorkspacePool*& current() {  // this thread's pool; null once the thread is exiting
    thread_local WorkspacePool* pool = nullptr;
    return pool;
  }
  static WorkspacePool* get() {
    thread_local struct Holder {
      WorkspacePool pool;
      Holder() { current() = &pool; }
      ~Holder() { current() = nullptr; }
    } holder;
    return current();
  }
};
BridgeSolver::WorkspacePool::~WorkspacePool() = default;

void BridgeSolver::WorkspaceDeleter::operator()(Workspace* w) const {
  WorkspacePool* pool = WorkspacePool::current();
  if (pool != nullptr && pool->free.size() < kPoolKeep) {
    pool->free.emplace_back(w);
  } else {
    delete w;
  }
}

BridgeSolver::BridgeSolver(BridgeParameters p, SolverAccuracy acc) : p_(p), acc_(acc) {
  validate(p_);
  if (!(acc_.rel_tol >= 1e-14 && acc_.rel_tol <= 1e-2))
    throw InputError("rel-tol", number(acc_.rel_tol), "allowed 1e-14 <= rel-tol <= 1e-2");
  WorkspacePool* pool = WorkspacePool::get();
  if (pool != nullptr && !pool->free.empty()) {
    work_.reset(pool->free.back().release());
    pool->free.pop_back();
  } else {
    work_.reset(new Workspace);
  }
}

// Distance of the meridian from leaving the admissible set at filling angle d1 (rad): positive
// while psi0 stays below 90 deg - margin and psi1 - psi0 above the margin (header comment).
double BridgeSolver::room(double d1) const {
  const double theta = p_.theta_deg * kDegree;
  const double psi0 = d1 + theta - 0.5 * pi;
  const double d2 = delta2_from_force(force_on_sphere(1.0 / p_.r, d1, theta, p_.ustar));
  const double psi1 = 0.5 * pi - d2 - theta;
  return std::min(0.5 * pi - kGraphMarginRad - psi0, psi1 - psi0 - interval_margin(p_.theta_deg));
}

// Where room() is strictly decreasing: on (0, 90 deg - theta/2] the force on the smaller sphere,
// F*(delta1) = sin(delta1) sin(delta1 + theta)/r + u*/(2 r^2) sin^2(delta1), rises (its derivative
// sin(2 delta1 + theta)/r + u*/(2 r^2) sin(2 delta1) is positive there), so delta2 does not fall,
// and both terms of room() fall at least as fast as delta1 rises.
double BridgeSolver::monotone_room_end() const { return 0.5 * pi - 0.5 * p_.theta_deg * kDegree; }

double BridgeSolver::max_delta1() const {
  if (max_delta1_ >= 0.0) return max_delta1_;
  // The first delta1 at which room() reaches 0. On (0, monotone_room_end()] room() is decreasing, so
  // one evaluation there tells whether the root lies inside; beyond, a coarse scan (step
  // (180 deg - theta)/128) finds the first sign change. Then regula falsi (Illinois) on the bracket
  // to machine precision, keeping the admissible end (room > 0).
  const double theta = p_.theta_deg * kDegree;
  const double upper = pi - theta;
  constexpr int kScan = 128;
  const double mono = monotone_room_end();
  double lo = 0.0, hi = upper;
  double f_lo = room(0.0), f_hi = 0.0;
  const double f_mono = room(mono);
  if (f_mono <= 0.0) {
    hi = mono;
    f_hi = f_mono;
  } else {
    lo = mono;
    f_lo = f_mono;
    bool found = false;
    for (int k = 1; k <= kScan; ++k) {
      const double d1 = upper * k / kScan;
      if (d1 <= mono) continue;
      const double f = room(d1);
      if (f <= 0.0) {
        hi = d1;
        f_hi = f;
        found = true;
        break;
      }
      lo = d1;
      f_lo = f;
    }
    if (!found) f_hi = room(hi);
  }
  int side = 0;  // Illinois: halve the weight of an end that stays twice
  for (int it = 0; it < 200 && hi - lo > 4e-16 * hi; ++it) {
    double x = (f_hi < 0.0 && f_lo > 0.0) ? lo + (hi - lo) * f_lo / (f_lo - f_hi) : 0.5 * (lo + hi);
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    if (it % 8 == 7) x = 0.5 * (lo + hi);  // a bisection now and then bounds the worst case
    const double f = room(x);
    if (f > 0.0) {
      lo = x;
      f_lo = f;
      if (side == 1) f_hi *= 0.5;
      side = 1;
    } else {
      hi = x;
      f_hi = f;
      if (side == -1) f_lo *= 0.5;
      side = -1;
    }
  }
  max_delta1_ = lo;
  return max_delta1_;
}

BridgeSolver::~BridgeSolver() = default;
BridgeSolver::BridgeSolver(BridgeSolver&&) noexcept = default;
BridgeSolver& BridgeSolver::operator=(BridgeSolver&&) noexcept = default;

double BridgeSolver::delta2_from_force(double force) const {
  // sin d2 sin(d2 + theta) + u*/2 sin^2 d2 = F*, increasing on [0, 90 deg - theta/2]. With
  // a = cos theta + u*/2 the left side is (a - a cos 2d2 + sin theta sin 2d2)/2 = (a - R cos(2 d2 + phi))/2,
  // R = hypot(a, sin theta), phi = atan2(sin theta, a) in [0, theta]: closed form
  // d2 = (acos((a - 2F*)/R) - phi)/2, 2 d2 + phi in [0, 180 deg] on the monotone range; two Newton
  // steps polish it to machine precision.
  const double theta = p_.theta_deg * kDegree;
  const double d2_top = 0.5 * pi - 0.5 * theta;
  auto residual = [&](double d2) { return force_on_sphere(1.0, d2, theta, p_.ustar) - force; };
  if (force <= 0.0) return 0.0;
  const double f_top = residual(d2_top);
  if (f_top <= 0.0) return d2_top;  // only r = 1 at its largest delta1
  const double a = std::cos(theta) + 0.5 * p_.ustar, st = std::sin(theta);
  const double radius = std::hypot(a, st), phi = std::atan2(st, a);
  // sin^2(d2 + phi/2) = (1 - cos(2 d2 + phi))/2 = (R - a + 2F*)/(2R), R - a = sin^2 theta/(R + a):
  // asin of its root where that is well conditioned (small d2), acos of cos(2 d2 + phi) elsewhere.
  const double sin2 = (st * st / (radius + a) + 2.0 * force) / (2.0 * radius);
  const double half = sin2 < 0.5 ? std::asin(std::sqrt(sin2))
                                  : 0.5 * std::acos(std::clamp((a - 2.0 * force) / radius, -1.0, 1.0));
  double d2 = std::clamp(half - 0.5 * phi, 0.0, d2_top);
  double f = residual(d2);
  for (int it = 0; it < 2 && f != 0.0; ++it) {
    // d/d d2 of the left side: sin(2 d2 + theta) + u*/2 sin(2 d2) > 0 inside the range.
    const double slope = std::sin(2.0 * d2 + theta) + 0.5 * p_.ustar * std::sin(2.0 * d2);
    if (!(slope > 0.0)) break;
    const double next = d2 - f / slope;
    if (!(next > 0.0 && next <= d2_top)) break;
    const double f_next = residual(next);
    if (!(std::fabs(f_next) < std::fabs(f))) break;
    d2 = next;
    f = f_next;
  }
  if (std::fabs(f) > 1e-12 * force) {  // not expected; the bracketed root as a safety net
    d2 = roots::brent(residual, 0.0, d2_top, -force, f_top, 0.0);
  }
  return d2;
}

BridgeProperties BridgeSolver::solve_delta1(double delta1_rad) const { return solve(delta1_rad).properties; }

// index < 0: a single solve; otherwise entry `index` of a batch of `count` (named in the message).
void BridgeSolver::check_delta1(double delta1_rad, long index, std::size_t count) const {
  // Inside the range where room() decreases, room(delta1) > 0 already proves delta1 < max_delta1()
  // (one evaluation instead of locating max_delta1).
  if (max_delta1_ < 0.0 && delta1_rad > 0.0 && delta1_rad <= monotone_room_end() && room(delta1_rad) > 0.0) return;
  if (!(delta1_rad > 0.0 && delta1_rad <= max_delta1() * (1.0 + 1e-14))) {
    const std::string where = index < 0 ? "" : fmt::format("entry {} of {} of the batch: ", index, count);
    throw InputError("delta1", number(delta1_rad / kDegree),
                     fmt::format("{}allowed 0 < delta1 <= {} deg for r = {}, theta = {} deg, ustar = {} "
                                 "(the meridian must stay a graph: psi in (-90, 90) deg, psi0 < psi1)",
                                 where, max_delta1_ / kDegree, p_.r, p_.theta_deg, p_.ustar));
  }
}

BridgeSolver::Setup BridgeSolver::setup(double delta1_rad) const {
  Setup st;
  // (delta1 passed check_delta1: either below max_delta1, or within 1e-14 above it and clamped)
  const double d1 = max_delta1_ >= 0.0 ? std::min(delta1_rad, max_delta1_) : delta1_rad;
  const double r = p_.r, u = p_.ustar;
  const double theta = p_.theta_deg * kDegree;
  const double radius1 = 1.0 / r;  // smaller sphere (lengths / R2)

  const double force = force_on_sphere(radius1, d1, theta, u);
  const double d2 = delta2_from_force(force);
  const double psi0 = d1 + theta - 0.5 * pi;
  const double psi1 = 0.5 * pi - d2 - theta;
  const double rho0 = radius1 * std::sin(d1);
  const double rho1 = std::sin(d2);
  const bool crosses_neck = psi0 < 0.0 && psi1 > 0.0;
  st.neck = crosses_neck ? 2.0 * force / (1.0 + std::sqrt(1.0 + 2.0 * u * force))  // (sqrt(1+2u*F*)-1)/u*
                         : std::min(rho0, rho1);
  st.d1 = d1;
  st.d2 = d2;
  st.force = force;
  st.psi0 = psi0;
  st.psi1 = psi1;

  // Absolute tolerances from the magnitudes of each integral (mean of the end integrands times the
  // psi interval): all integrands are positive, so relative control takes over as they grow.
  // (The end integrands are also the end-point terms of the derivatives along the family below.)
  MeridianIntegrator::state_rates(psi0, rho0, u, st.s0);
  MeridianIntegrator::state_rates(psi1, rho1, u, st.s1);
  MeridianIntegrator::quadrature_rates(psi0, rho0, u, st.q0);
  MeridianIntegrator::quadrature_rates(psi1, rho1, u, st.q1);
  st.segment.psi0 = psi0;
  st.segment.psi1 = psi1;
  st.segment.force = force;
  const double span = 0.5 * (psi1 - psi0);
  st.segment.integral_scale[0] = std::max((st.s0[0] + st.s1[0]) * span, 1e-300);
  for (int k = 0; k < 6; ++k) st.segment.integral_scale[k + 1] = std::max((st.q0[k] + st.q1[k]) * span, 1e-300);
  return st;
}

BridgeSolution BridgeSolver::solve(double delta1_rad) const {
  check_delta1(delta1_rad, -1, 1);
  const Setup st = setup(delta1_rad);
  MeridianTolerances tol;
  tol.rel_tol = acc_.rel_tol;
  tol.integral_scale = st.segment.integral_scale;
  const MeridianIntegrals m = work_->integrator.integrate(st.psi0, st.psi1, st.force, p_.ustar, tol);
  ++solve_count_;
  return finish(st, m);
}

template <class Out, class Record>
void BridgeSolver::batch(std::span<const double> delta1s_rad, bool family_derivatives, std::vector<Out>& out,
                         Record&& record) const {
  out.clear();
  if (delta1s_rad.empty()) return;
  for (std::size_t k = 0; k < delta1s_rad.size(); ++k)
    check_delta1(delta1s_rad[k], static_cast<long>(k), delta1s_rad.size());
  Workspace& w = *work_;
  w.setups.clear();
  w.segments.clear();
  for (double d1 : delta1s_rad) {
    w.setups.push_back(setup(d1));
    w.segments.push_back(w.setups.back().segment);
  }
  w.integrals.resize(w.segments.size());
  w.integrator.integrate_batch(w.segments, p_.ustar, acc_.rel_tol, w.integrals, family_derivatives);
  solve_count_ += static_cast<long>(w.segments.size());
  out.reserve(w.segments.size());
  for (std::size_t k = 0; k < w.segments.size(); ++k) out.push_back(record(finish(w.setups[k], w.integrals[k])));
}

std::vector<BridgeSolution> BridgeSolver::solve_batch(std::span<const double> delta1s_rad) const {
  std::vector<BridgeSolution> out;
  batch(delta1s_rad, true, out, [](BridgeSolution&& s) { return std::move(s); });
  return out;
}

std::vector<BridgeProperties> BridgeSolver::solve_delta1_batch(std::span<const double> delta1s_rad) const {
  // The records only: without the two F-derivative integrals (5 entries per bridge instead of 7).
  std::vector<BridgeProperties> out;
  batch(delta1s_rad, false, out, [](BridgeSolution&& s) { return s.properties; });
  return out;
}

BridgeSolution BridgeSolver::finish(const Setup& st, const MeridianIntegrals& m) const {
  const double r = p_.r, u = p_.ustar;
  const double theta = p_.theta_deg * kDegree;
  const double radius1 = 1.0 / r;
  const double d1 = st.d1, d2 = st.d2, force = st.force;
  const double* s0 = st.s0;
  const double* s1 = st.s1;
  const double* q0 = st.q0;
  const double* q1 = st.q1;

  BridgeSolution out;
  out.delta1_rad = d1;
  out.delta2_rad = d2;
  out.axial_length = m.axial_length;
  out.steps = m.steps;

  BridgeProperties& b = out.properties;
  b.r = r;
  b.theta_deg = p_.theta_deg;
  b.ustar = u;
  b.delta1_deg = d1 / kDegree;
  b.delta2_deg = d2 / kDegree;
  b.force = force;
  const double om1 = one_minus_cos(d1), om2 = one_minus_cos(d2);
  b.gap = m.axial_length - radius1 * om1 - om2;
  b.volume = m.volume_integral - cap_volume(radius1, d1) - cap_volume(1.0, d2);
  b.area = m.area;
  const double wetted_area = 2.0 * pi * (radius1 * radius1 * om1 + om2);  // S_sw
  b.energy = b.area + u * b.volume - std::cos(theta) * wetted_area;
  b.neck_radius = st.neck;

  // Eq. 4 tensors, [axial, transverse] (docs/bridge-math.md, section 4).
  b.mu_Vw = {b.volume, b.volume};
  const ClosedFormTensors closed = closed_form_tensors(radius1, d1, d2, theta);
  b.mu_Ssw = closed.mu_Ssw;
  b.mu_Gamma = closed.mu_Gamma;
  b.mu_Saw = {m.saw_axial, m.saw_transverse};  // [A - nn_ax, A - nn_tr]
  out.nn_axial = m.area - m.saw_axial;
  out.nn_transverse = m.area - m.saw_transverse;

  // Identity (Eq. 4 = Eq. 5): u*(mu_Vw + mu_Ssw) + (mu_Saw + mu_Gamma) = [2 pi F* |l*|, 0].
  const double lever = 2.0 * pi * force * (radius1 + 1.0 + b.gap);
  const double ax = u * (b.mu_Vw.axial + b.mu_Ssw.axial) + b.mu_Saw.axial + b.mu_Gamma.axial - lever;
  const double tr = u * (b.mu_Vw.transverse + b.mu_Ssw.transverse) + b.mu_Saw.transverse + b.mu_Gamma.transverse;
  b.identity_residual = std::hypot(ax, tr) / lever;

  // Exact derivatives along the family. F*(delta1) and delta2(F*) are explicit; the integrals
  // depend on delta1 through their end points and through F* (rho(psi; F*) at fixed psi).
  const double dforce = std::sin(2.0 * d1 + theta) * radius1 + 0.5 * u * std::sin(2.0 * d1) * radius1 * radius1;
  const double slope2 = std::sin(2.0 * d2 + theta) + 0.5 * u * std::sin(2.0 * d2);
  const double dd2 = slope2 > 0.0 ? dforce / slope2 : 0.0;
  // d psi0/d delta1 = 1, d psi1/d delta1 = -d delta2/d delta1; d cap(R, d)/dd = pi R^3 sin^3 d.
  const double dlength = -s1[0] * dd2 - s0[0] + dforce * m.dlength_dforce;
  const double dvolume_integral = -q1[0] * dd2 - q0[0] + dforce * m.dvolume_dforce;
  const double sin1 = std::sin(d1), sin2 = std::sin(d2);
  out.dforce_ddelta1 = dforce;
  out.ddelta2_ddelta1 = dd2;
  out.dgap_ddelta1 = dlength - radius1 * sin1 - sin2 * dd2;
  out.dvolume_ddelta1 = dvolume_integral - pi * radius1 * radius1 * radius1 * sin1 * sin1 * sin1 -
                        pi * sin2 * sin2 * sin2 * dd2;
  return out;
}

}  // namespace munsat::tablegen
