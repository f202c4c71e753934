#pragma once
// One axisymmetric liquid bridge between two spheres from the Laplace-Young equation,
// integrated with CVODES along the meridian (docs/bridge-math.md). Dimensionless throughout
// (scaling.hpp: lengths / R2, u* = u_c R2/gamma, F* = F/(2 pi gamma R2), ...).
//
// Method: the tangent angle psi is the independent variable on [psi0, psi1],
//   psi0 = delta1 + theta - 90 deg (smaller sphere), psi1 = 90 deg - delta2 - theta (larger one),
// with delta2 from the first integral F* = rho cos psi + u*/2 rho^2 (closed form polished by Newton,
// machine precision). rho(psi) follows from the same first integral, so the CVODES state is z alone;
// CVODES quadratures for the volume, the area and mu_Saw, plus two F-derivatives that give
// d(gap)/d(delta1) and d(V*)/d(delta1) exactly (used at the fold).
//
// Admissible filling angles (decision, see BridgeSolver::max_delta1): delta1 may exceed
// 90 deg - theta. The meridian stays a graph over the axis as long as psi stays in (-90, 90) deg;
// since psi rises monotonically (d psi/ds = cos psi/rho + u* > 0) this holds while
//   psi0 < 90 deg - kGraphMarginRad   and   psi1 - psi0 > interval_margin(theta),
// and delta2 always stays in the monotone range [0, 90 deg - theta/2] for r >= 1. Beyond
// delta1 + theta = 90 deg the meridian leaves the smaller sphere with psi0 >= 0 (the liquid wets
// more than the near hemisphere of the smaller sphere); the meniscus still lies outside both
// solids because psi >= psi0 exceeds the solid's tangent angle everywhere ahead.
//
// Thread safety: a BridgeSolver owns CVODES memory that every solve reuses (CVodeReInit), so the
// const solve methods mutate internal scratch state: use one BridgeSolver per thread (or per
// curve); never call one object from two threads at once. Objects are movable, not copyable.
// A destroyed solver's CVODES memory goes to a small pool of the destroying thread, from which the
// next solver built on that thread takes it (no CVODES allocation per curve).
#include <algorithm>
#include <memory>
#include <numbers>
#include <span>
#include <vector>

#include "common/bridge_properties.hpp"

namespace munsat::tablegen {

struct MeridianIntegrals;  // tablegen/meridian_integrator.hpp

// The family parameters: fixed for one (r, theta, u*) curve.
struct BridgeParameters {
  double r = 1.0;          // R2/R1 >= 1
  double theta_deg = 0.0;  // [0, 90)
  double ustar = 0.0;      // >= 0
};

// A single accuracy knob: the CVODES relative tolerance (absolute tolerances derive from it and
// from the magnitudes of each integral) and the stopping tolerances of the family's root finders.
// The global error of the variable-order Adams method is ~10-200 x rel_tol (largest at small u*
// where psi0 nears -90 deg, and in V* = int pi rho^2 dz - caps, which cancels). Default 1e-11:
// over r in [1, 10], theta in [0, 60] deg, u* in [0.5, 5000], gaps from contact to 0.995 d_rupt
// the worst relative deviation from tests/reference_meridian.hpp is ~9e-10 (test_bridge_family,
// 567 bridges; it was ~2.5e-9 with z and rho both as CVODES states, ~8e-9 then at 1e-10);
// identity residual <= ~1e-10. Cost: ~60 CVODES steps, ~54 us CPU per solve at 1e-11 on the
// shared 2-core VM (test BridgeSolverCost.MicrosecondsPerSolve prints the numbers).
struct SolverAccuracy {
  double rel_tol = 1e-11;
};

// Ranges where the solver is checked against analytic limits (test_bridge_solver, SolverRange...: the
// sphere-plane limit F* r, d_rupt r at r = u* up to 1e12, and 1 - F* ~ u*^-1/2 at contact up to
// u* = 1e12). CVODES fails from u* ~ 1e13 and returns wrong values from r ~ 1e16.
inline constexpr double kMaxRadiusRatio = 1e12;
inline constexpr double kMaxUstar = 1e12;
// Near 90 deg the fold gap scales as (90 deg - theta)^2 (checked to 89.999999 deg); within 1e-6 deg of
// 90 the distance 90 - theta carries less than 8 significant digits in double precision.
inline constexpr double kMaxThetaDeg = 89.999999;

// Throws munsat::InputError for parameters outside their ranges (1 <= r <= kMaxRadiusRatio,
// 0 <= theta <= kMaxThetaDeg, 0 <= u* <= kMaxUstar, all finite).
void validate(const BridgeParameters& p);

// Smallest admissible separation of psi0 from 90 deg (rad), and of psi1 from psi0 away from
// theta = 90 deg.
inline constexpr double kGraphMarginRad = 1e-3;
// Near theta = 90 deg the whole tangent-angle interval psi1 - psi0 is below 2 (90 deg - theta), and
// the family reaches its fold and contact at psi1 - psi0 ~ (90 deg - theta)/2: the interval margin is
// then a fraction of 90 deg - theta (the same 1e-3 rad elsewhere, i.e. for theta < 90 - 5.7 deg).
inline constexpr double kIntervalMarginFraction = 1e-2;
inline double interval_margin(double theta_deg) {
  return std::min(kGraphMarginRad, kIntervalMarginFraction * (90.0 - theta_deg) * std::numbers::pi / 180.0);
}

// One solve with its diagnostics and exact derivatives along the family (per radian of delta1).
struct BridgeSolution {
  BridgeProperties properties;  // rupture_gap left 0 (a family property)
  double delta1_rad = 0.0, delta2_rad = 0.0;
  double axial_length = 0.0;        // L, z-extent of the meridian
  double nn_axial = 0.0;            // int 2 pi rho sin^2 psi ds (YADE nn33)
  double nn_transverse = 0.0;       // int pi rho cos^2 psi ds   (YADE nn11)
  double dgap_ddelta1 = 0.0;        // d d*/d delta1
  double dvolume_ddelta1 = 0.0;     // d V*/d delta1
  double dforce_ddelta1 = 0.0;      // d F*/d delta1
  double ddelta2_ddelta1 = 0.0;     // d delta2/d delta1
  long steps = 0;                     // CVODES steps
};

class BridgeSolver {
 public:
  explicit BridgeSolver(BridgeParameters p, SolverAccuracy acc = {});
  ~BridgeSolver();
  BridgeSolver(BridgeSolver&&) noexcept;
  BridgeSolver& operator=(BridgeSolver&&) noexcept;

  // The bridge whose contact line on the smaller sphere sits at filling angle delta1 (rad).
  // rupture_gap is left 0 (a family property). Throws munsat::InputError on an inadmissible
  // delta1 (outside (0, max_delta1()]), std::runtime_error if CVODES fails.
  BridgeProperties solve_delta1(double delta1_rad) const;
  BridgeSolution solve(double delta1_rad) const;
  // A curve of bridges (YADE's solveLaplace_uc task: one (r, theta, u*), a list of filling angles)
  // in ONE CVODES integration (MeridianIntegrator::integrate_batch: each meridian on its own psi
  // interval mapped to a common t in [0, 1], the error test applied to every bridge separately), so
  // CVODES's per-step cost is shared by the list. Same records as solve()/solve_delta1() at each
  // delta1, in the order given (steps: the batch's step count). All delta1s are checked before any
  // integration: an inadmissible one throws munsat::InputError naming its value and its index.
  std::vector<BridgeSolution> solve_batch(std::span<const double> delta1s_rad) const;
  // The records only (as solve_delta1 per delta1): leaves out the two integrals that only the
  // derivatives along the family need (dgap_ddelta1, dvolume_ddelta1), so 5 integrated and
  // error-controlled entries per bridge instead of 7.
  std::vector<BridgeProperties> solve_delta1_batch(std::span<const double> delta1s_rad) const;
  // Largest admissible delta1 (rad) for this (r, theta, u*) (see the header comment). Located on
  // first use (a solve below 90 deg - theta/2 does not need it) and kept.
  double max_delta1() const;
  // delta2 (rad) on the larger sphere for a given F* (machine precision, bracketed).
  double delta2_from_force(double force) const;
  const BridgeParameters& parameters() const { return p_; }
  const SolverAccuracy& accuracy() const { return acc_; }
  // Number of meridian integrations done by this object (a cost diagnostic).
  long solve_count() const { return solve_count_; }

 private:
  BridgeParameters p_;
  SolverAccuracy acc_;
  mutable double max_delta1_ = -1.0;  // < 0: not located yet
  mutable long solve_count_ = 0;
  struct Workspace;
  struct WorkspacePool;  // per-thread recycling of workspaces (CVODES memory)
  struct WorkspaceDeleter {
    void operator()(Workspace* w) const;
  };
  std::unique_ptr<Workspace, WorkspaceDeleter> work_;
  double room(double delta1_rad) const;
  double monotone_room_end() const;
  struct Setup;
  void check_delta1(double delta1_rad, long index, std::size_t count) const;
  Setup setup(double delta1_rad) const;
  template <class Out, class Record>
  void batch(std::span<const double> delta1s_rad, bool family_derivatives, std::vector<Out>& out, Record&& record) const;
  BridgeSolution finish(const Setup& st, const MeridianIntegrals& m) const;  // CVODES memory, reused by every solve
};

}  // namespace munsat::tablegen
