#pragma once
// One axisymmetric liquid bridge between two spheres from the Laplace-Young equation,
// integrated with CVODES along the meridian (bridge-math.md). Dimensionless throughout.
#include "common/bridge_properties.hpp"

namespace munsat::tablegen {

// The family parameters: fixed for one (r, theta, u*) curve.
struct BridgeParameters {
  double r = 1.0;          // R2/R1 >= 1
  double theta_deg = 0.0;  // [0, 90)
  double ustar = 0.0;      // >= 0
};

// A single accuracy knob: CVODES relative tolerance (absolute ones derive from it) and the
// root-finding tolerances of the family.
struct SolverAccuracy {
  double rel_tol = 1e-10;
};

// Throws munsat::InputError for parameters outside their ranges.
void validate(const BridgeParameters& p);

class BridgeSolver {
 public:
  explicit BridgeSolver(BridgeParameters p, SolverAccuracy acc = {});
  // The bridge whose contact line on the smaller sphere sits at filling angle delta1 (rad).
  // rupture_gap is left 0 (a family property). Throws on an inadmissible delta1.
  BridgeProperties solve_delta1(double delta1_rad) const;
  // Largest admissible delta1 (rad) for this (r, theta, u*).
  double max_delta1() const;
  const BridgeParameters& parameters() const { return p_; }
  const SolverAccuracy& accuracy() const { return acc_; }

 private:
  BridgeParameters p_;
  SolverAccuracy acc_;
};

}  // namespace munsat::tablegen
