#pragma once
// The ETA of a stage without a fixed end (compact, stabilize, wet): from the trend of its own
// convergence measure c, which ends the stage when it falls below 1. For the stages that hold an
// isotropic stress, c = max(unbalanced / unbalanced_tol, max_k |Sigma_kk - p| / (stress_tol p)).
// Between two progress lines the measure is taken to decay geometrically,
//   log c(step) = log c0 + slope (step - step0),
// and the steps left are -log(c) / slope. While c does not fall by more than 1 % between two lines
// there is no estimate from the trend; the stage's max_steps still bound it.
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
    const bool have_trend = stage == stage_ && step > step0_;
    const double slope = have_trend ? (log_c - log_c0_) / static_cast<double>(step - step0_) : 0.0;
    const double log_c0_prev = log_c0_;
    stage_ = stage;
    step0_ = step;
    log_c0_ = log_c;
    // falling: by more than 1 % since the last line (a flat measure, e.g. before the spheres of a
    // compaction touch, gives no estimate rather than a wild one)
    if (!have_trend || !(slope < 0.0) || !(log_c0_prev - log_c > 0.01)) return nan;
    return log_c > 0.0 ? -log_c / slope : 0.0;
  }

 private:
  int stage_ = -1;
  std::int64_t step0_ = 0;
  double log_c0_ = 0.0;
};

}  // namespace munsat::runtime
