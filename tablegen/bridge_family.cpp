// The family of bridges at fixed (r, theta, u*): fold, stable branch, bridge at a given gap
// (docs/bridge-math.md, section 5). Method notes in bridge_family.hpp.
#include "tablegen/bridge_family.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "common/input_error.hpp"

#include "tablegen/meridian_root_finding.hpp"

namespace munsat::tablegen {
namespace {

constexpr int kFoldScan = 10;    // fold grid delta1_k = max_delta1 (k/kFoldScan)^2, k <= kFoldScan
constexpr int kFoldStart = 4;    // first grid point tried
constexpr int kBranchScan = 8;   // samples of the stable branch
// Relative, in delta1. d* is flat at the fold (error ~ tol^2), and quantities linear in delta1
// there (V*, F*) are then off by ~1e-11 relative: far below the solver's own error.
constexpr double kFoldDelta1Tol = 1e-11;

}  // namespace

// delta1 where the cubic Hermite model of d*(delta1) between two samples (values and exact
// slopes) equals the target gap: bisection on the model, which falls between the samples.
double BridgeFamily::hermite_root(const BranchSample& a, const BranchSample& b, double gap) {
  const double h = b.delta1 - a.delta1;
  auto model = [&](double t) {  // t in [0, 1]
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * a.gap + (t3 - 2 * t2 + t) * h * a.slope + (-2 * t3 + 3 * t2) * b.gap +
           (t3 - t2) * h * b.slope;
  };
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (model(mid) > gap ? lo : hi) = mid;
  }
  return a.delta1 + 0.5 * (lo + hi) * h;
}

BridgeSolution BridgeFamily::solve(double delta1) const {
  BridgeSolution s = solver_.solve(delta1);
  s.properties.rupture_gap = rupture_gap_;
  return s;
}

BridgeFamily::BridgeFamily(BridgeParameters p, SolverAccuracy acc) : solver_(p, acc) {
  const double d1_max = solver_.max_delta1();
  auto slope = [&](double d1) { return solver_.solve(d1).dgap_ddelta1; };

  // 1. Bracket the fold d*'(delta1) = 0 (d* rises, then falls) on the grid
  //    delta1_k = max_delta1 (k/kFoldScan)^2, starting at k = kFoldStart and walking towards the
  //    sign change (below k = 1 by factors of 4). Starting mid-range skips the small filling angles
  //    at small u*, where psi0 nears -90 deg and a solve costs several times more.
  auto grid = [&](int k) {
    return k >= 1 ? d1_max * (double(k) / kFoldScan) * (double(k) / kFoldScan)
                  : d1_max / (kFoldScan * kFoldScan) * std::pow(0.25, 1 - k);
  };
  double lo = 0.0, hi = 0.0, slope_lo = 0.0, slope_hi = 0.0;
  bool bracketed = false;
  {
    int k = kFoldStart;
    double x = grid(k), s = slope(x);
    const int direction = s > 0.0 ? +1 : -1;
    for (int walk = 0; walk < 60; ++walk) {
      const int next_k = k + direction;
      if (next_k > kFoldScan) break;  // d* still rising at max_delta1
      const double next_x = grid(next_k), next_s = slope(next_x);
      if ((next_s > 0.0) != (s > 0.0)) {
        lo = std::min(x, next_x);
        hi = std::max(x, next_x);
        slope_lo = (lo == x) ? s : next_s;
        slope_hi = (hi == x) ? s : next_s;
        bracketed = true;
        break;
      }
      k = next_k;
      x = next_x;
      s = next_s;
    }
    if (!bracketed && direction < 0) throw std::runtime_error("BridgeFamily: no rising part of d*(delta1) found");
  }
  if (!bracketed)  // d* still rising at the largest admissible delta1: the fold is out of reach
    throw InputError("theta", fmt::format("{}", p.theta_deg),
                     fmt::format("no rupture point (fold of d*(delta1)) below the largest admissible filling angle "
                                 "{} deg for r = {}, ustar = {}: the contact angle is too close to 90 deg for this "
                                 "solver (the meridian interval psi1 - psi0 shrinks to zero)",
                                 d1_max / std::numbers::pi * 180.0, p.r, p.ustar));
  rupture_delta1_ = roots::brent(slope, lo, hi, slope_lo, slope_hi, kFoldDelta1Tol * hi);
  const BridgeSolution fold = solver_.solve(rupture_delta1_);
  rupture_gap_ = fold.properties.gap;

  // 2. Sample the stable branch up to contact, a local minimum of d*, or max_delta1.
  branch_ = {{rupture_delta1_, rupture_gap_, 0.0}};
  min_gap_ = rupture_gap_;
  min_gap_delta1_ = rupture_delta1_;
  reaches_contact_ = rupture_gap_ <= 0.0;
  if (reaches_contact_) {
    min_gap_ = 0.0;
    return;
  }
  const double f_tol = 1e-3 * acc.rel_tol * rupture_gap_;
  for (int j = 1; j <= kBranchScan; ++j) {
    const double d1 = rupture_delta1_ + (d1_max - rupture_delta1_) * double(j) / kBranchScan;
    const BridgeSolution s = solver_.solve(d1);
    const BranchSample previous = branch_.back();
    if (s.properties.gap <= 0.0) {  // contact between the last two samples: d* = 0 there
      auto eval = [&](double x) {
        const BridgeSolution b = solver_.solve(x);
        return std::make_tuple(b.properties.gap, b.dgap_ddelta1, x);
      };
      const double guess = previous.delta1 + (d1 - previous.delta1) * previous.gap / (previous.gap - s.properties.gap);
      const auto [gap, gap_slope, contact] =
          roots::newton_in_falling_bracket(eval, previous.delta1, d1, guess, 4e-16 * d1, f_tol);
      branch_.push_back({contact, gap, gap_slope});
      min_gap_ = 0.0;
      min_gap_delta1_ = contact;
      reaches_contact_ = true;
      return;
    }
    if (s.dgap_ddelta1 >= 0.0) {  // d* turns back up: the branch ends at the local minimum
      const double end = roots::brent(slope, previous.delta1, d1, previous.slope, s.dgap_ddelta1, kFoldDelta1Tol * d1);
      const double end_gap = solver_.solve(end).properties.gap;
      branch_.push_back({end, end_gap, 0.0});
      min_gap_ = end_gap;
      min_gap_delta1_ = end;
      return;
    }
    branch_.push_back({d1, s.properties.gap, s.dgap_ddelta1});
  }
  min_gap_ = branch_.back().gap;
  min_gap_delta1_ = branch_.back().delta1;
}

// The construction scan spaces samples over [delta1_rupt, max_delta1]; the branch often ends within
// its first interval (large u*). Newton's first guess comes from the samples, so on the first
// stable_at_gap call space them over the branch itself: kBranchScan intervals from fold to end.
// (Lazy, so that users who only need the fold and the branch ends do not pay for it.)
void BridgeFamily::resample_branch() const {
  if (branch_resampled_) return;
  branch_resampled_ = true;
  const BranchSample fold = branch_.front(), end = branch_.back();
  if (branch_.size() >= kBranchScan / 2 + 2) return;  // already resolved well enough
  branch_.assign(1, fold);
  for (int j = 1; j < kBranchScan; ++j) {
    const double d1 = fold.delta1 + (end.delta1 - fold.delta1) * double(j) / kBranchScan;
    const BridgeSolution s = solver_.solve(d1);
    branch_.push_back({d1, s.properties.gap, s.dgap_ddelta1});
  }
  branch_.push_back(end);
}

BridgeProperties BridgeFamily::rupture_bridge() const { return solve(rupture_delta1_).properties; }

std::optional<BridgeProperties> BridgeFamily::stable_at_gap(double gap) const {
  auto s = stable_solution_at_gap(gap);
  if (!s) return std::nullopt;
  return s->properties;
}

std::optional<BridgeSolution> BridgeFamily::stable_solution_at_gap(double gap) const {
  if (!std::isfinite(gap) || gap < -kContactRoundOff) return std::nullopt;
  gap = std::max(gap, 0.0);
  const double slack = 1e-12 * rupture_gap_;  // rounding of a gap computed from rupture_gap()
  if (gap > rupture_gap_ + slack) return std::nullopt;
  if (gap >= rupture_gap_) return solve(rupture_delta1_);
  if (gap < min_gap_ - slack) return std::nullopt;
  if (gap <= min_gap_) {
    BridgeSolution s = solve(min_gap_delta1_);
    if (reaches_contact_) s.properties.gap = 0.0;  // contact: d* = 0 (the root found to ~f_tol)
    return s;
  }

  resample_branch();
  // Sample interval j with branch_[j].gap >= gap > branch_[j+1].gap (gaps fall along the branch).
  std::size_t j = 0;
  while (j + 2 < branch_.size() && branch_[j + 1].gap >= gap) ++j;
  const BranchSample& a = branch_[j];
  const BranchSample& b = branch_[j + 1];
  const double guess = hermite_root(a, b, gap);
  const double f_tol = 1e-3 * solver_.accuracy().rel_tol * rupture_gap_;
  auto eval = [&](double x) {
    BridgeSolution s = solve(x);
    const double residual = s.properties.gap - gap;
    const double derivative = s.dgap_ddelta1;
    return std::make_tuple(residual, derivative, std::move(s));
  };
  auto result = roots::newton_in_falling_bracket(eval, a.delta1, b.delta1, guess, 4e-16 * b.delta1, f_tol);
  return std::get<2>(std::move(result));
}

}  // namespace munsat::tablegen
