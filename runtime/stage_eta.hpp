#pragma once
// The ETA of a stage without a fixed end (compact, stabilize, wet; the quench of a generate
// stage): from the trend of its own convergence measure c, which ends the stage when it falls
// below 1. For the stages that hold an isotropic stress,
// c = max(unbalanced / unbalanced_tol, max_k |Sigma_kk - p| / (stress_tol p)).
// The measure is taken to decay geometrically from a reference point (step0, c0),
//   log c(step) = log c0 + slope (step - step0),
// and the steps left are -log(c) / slope. The reference moves to the current point once c has
// moved by more than 1 % from it, so a slow run (few steps between progress lines: a large
// packing) measures its trend over as many lines as that takes. Until then the last estimate is
// carried on, counted down by the steps since, for at most as many steps as its own trend
// spanned; with no such estimate, or c rising, there is none (NaN); the stage's max_steps still
// bound it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace munsat::runtime {

class ConvergenceEta {
 public:
  // Steps still to go at `step` of stage `stage` with measure c (> 0); NaN when the trend gives
  // none (the first call of a stage, c not falling, or c not finite).
  double steps_left(int stage, std::int64_t step, double c) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (!(c > 0.0) || !std::isfinite(c)) return nan;
    const double log_c = std::log(c);
    if (stage != stage_ || step <= step0_) {  // a new stage (or no steps since): a new reference
      stage_ = stage;
      reset(step, log_c);
      return nan;
    }
    const double moved = log_c - log_c0_;
    if (std::abs(moved) <= 0.01) {
      // within 1 % of the reference: the last estimate, counted down, while it is recent
      if (std::isfinite(last_) && log_c > 0.0 && step - last_step_ <= last_span_)
        return std::max(0.0, last_ - static_cast<double>(step - last_step_));
      return nan;
    }
    const double slope = moved / static_cast<double>(step - step0_);
    const std::int64_t span = step - step0_;
    reset(step, log_c);
    if (!(slope < 0.0)) return nan;  // rising
    last_ = log_c > 0.0 ? -log_c / slope : 0.0;
    last_step_ = step;
    last_span_ = span;
    return last_;
  }

 private:
  void reset(std::int64_t step, double log_c) {
    step0_ = step;
    log_c0_ = log_c;
    last_ = std::numeric_limits<double>::quiet_NaN();
  }
  int stage_ = -1;
  std::int64_t step0_ = 0;
  double log_c0_ = 0.0;
  double last_ = std::numeric_limits<double>::quiet_NaN();  // the last estimate, made at last_step_
  std::int64_t last_step_ = 0;
  std::int64_t last_span_ = 0;  // the steps its trend spanned
};

}  // namespace munsat::runtime
