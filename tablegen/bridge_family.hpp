#pragma once
// The one-parameter family of bridges at fixed (r, theta, u*): rupture distance (the fold of
// d*(delta1)) and the stable (larger-volume) branch below it, as in YADE's solveLaplace_uc.
//
// Construction (a few tens of solves):
//  1. The fold: d*'(delta1) (exact, from BridgeSolution::dgap_ddelta1) is bracketed by a scan of
//     delta1 in (0, max_delta1] and its root found by Brent's method to ~1e-11 in delta1; the
//     rupture distance d_rupt = d*(delta1_rupt) is then accurate to the solver's tolerance.
//  2. The stable branch delta1 in [delta1_rupt, delta1_end], along which d* falls. delta1 ranges
//     beyond 90 deg - theta (BridgeSolver's admissible range, see bridge_solver.hpp). The branch ends
//     at the first of: contact (d* = 0, then min_gap() = 0 and reaches_contact()), a local minimum
//     of d* (min_gap() > 0), or max_delta1 (min_gap() = d*(max_delta1) > 0). With the extended
//     delta1 range every curve of the default table reaches contact; if one does not, min_gap()
//     says where it ends and stable_at_gap() refuses smaller gaps.
//  3. stable_at_gap(gap): Newton's method on d*(delta1) - gap with the exact derivative, kept in a
//     bracket between two branch samples (bisection whenever a step would leave it), starting from
//     the root of the cubic Hermite model of d*(delta1) between them (typically 2-3 solves). The
//     first call re-spaces the branch samples between fold and branch end (7 solves, once).
//     Overlapping spheres (gap < -kContactRoundOff) are not handled: nullopt.
// A family whose d*(delta1) still rises at max_delta1 (no fold inside the admissible range: theta
// within ~1e-6 deg of 90) throws munsat::InputError naming theta rather than report a wrong fold.
// Checked (test_bridge_family, EveryCurveReaches...): every curve with r in [1, 1000], theta in [0, 89.5] deg,
// u* in [0, 5000] reaches contact once delta1 may exceed 90 deg - theta (e.g. r = 10, theta = 0,
// u* = 0: contact at delta1 = 98.4 deg); the min_gap() > 0 paths are kept for safety.
//
// Thread safety: as BridgeSolver (one object per thread or per curve). The const methods mutate
// the solver's scratch memory and the lazily refined branch samples: never share one object
// between threads.
#include <optional>
#include <vector>

#include "tablegen/bridge_solver.hpp"

namespace munsat::tablegen {

// Gaps within this distance below 0 (gap / R2) are contact: the round-off of a gap computed from
// positions and radii (a few ulp of 1).
inline constexpr double kContactRoundOff = 1e-14;

class BridgeFamily {
 public:
  explicit BridgeFamily(BridgeParameters p, SolverAccuracy acc = {});
  double rupture_gap() const { return rupture_gap_; }        // d_rupt / R2
  double rupture_delta1() const { return rupture_delta1_; }  // rad
  BridgeProperties rupture_bridge() const;                   // bridge at the fold (rupture_gap filled)
  // Smallest gap on the stable branch (0 when it reaches contact; > 0 when it ends above contact).
  double min_gap() const { return min_gap_; }
  bool reaches_contact() const { return reaches_contact_; }
  double branch_end_delta1() const { return min_gap_delta1_; }  // rad, where min_gap() is reached
  // Stable bridge at this gap (rupture_gap filled); nullopt when none exists (gap > d_rupt,
  // gap < min_gap, gap < -kContactRoundOff, or not finite). A gap in [-kContactRoundOff, 0] is
  // contact; the bridge at contact reports gap 0 exactly.
  std::optional<BridgeProperties> stable_at_gap(double gap) const;
  std::optional<BridgeSolution> stable_solution_at_gap(double gap) const;
  const BridgeSolver& solver() const { return solver_; }

 private:
  BridgeSolution solve(double delta1) const;
  BridgeSolver solver_;
  double rupture_delta1_ = 0.0, rupture_gap_ = 0.0, min_gap_ = 0.0, min_gap_delta1_ = 0.0;
  bool reaches_contact_ = false;
  // Samples of the stable branch (delta1 increasing, gap decreasing, exact slopes) from which a
  // cubic Hermite model gives Newton's first guess.
  struct BranchSample {
    double delta1, gap, slope;
  };
  mutable std::vector<BranchSample> branch_;  // refined lazily by stable_at_gap (see .cpp)
  mutable bool branch_resampled_ = false;
  void resample_branch() const;
  static double hermite_root(const BranchSample& a, const BranchSample& b, double gap);
};

}  // namespace munsat::tablegen
