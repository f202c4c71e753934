#pragma once
// The one-parameter family of bridges at fixed (r, theta, u*): rupture distance (the fold of
// d*(delta1)) and the stable (larger-volume) branch below it, as in YADE's solveLaplace_uc.
#include <optional>

#include "tablegen/bridge_solver.hpp"

namespace munsat::tablegen {

class BridgeFamily {
 public:
  explicit BridgeFamily(BridgeParameters p, SolverAccuracy acc = {});
  double rupture_gap() const;                 // d_rupt / R2
  double rupture_delta1() const;              // rad
  BridgeProperties rupture_bridge() const;    // bridge at the fold
  // Smallest gap on the stable branch (0 when it reaches contact; > 0 when it ends above contact).
  double min_gap() const;
  bool reaches_contact() const;
  // Stable bridge at this gap; nullopt when none exists (gap > d_rupt or gap < min_gap).
  std::optional<BridgeProperties> stable_at_gap(double gap) const;
  const BridgeSolver& solver() const { return solver_; }

 private:
  BridgeSolver solver_;
  double rupture_delta1_ = 0.0, rupture_gap_ = 0.0, min_gap_ = 0.0, min_gap_delta1_ = 0.0;
};

}  // namespace munsat::tablegen
