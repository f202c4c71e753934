#include "tablegen/table_generator.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "common/memory_guard.hpp"
#include "tablegen/bridge_family.hpp"
#include "tablegen/table_certify.hpp"

namespace munsat::tablegen {

namespace ts = table_schema;

namespace {

// Step of the fold's second difference, relative to its filling angle (see solve_curve).
constexpr double kFoldStep = 0.02;

void store_values(double* q, const BridgeProperties& b) {
  q[ts::kGap] = b.gap;
  q[ts::kVolume] = b.volume;
  q[ts::kForce] = b.force;
  q[ts::kDelta1] = b.delta1_deg;
  q[ts::kDelta2] = b.delta2_deg;
  q[ts::kNeckRadius] = b.neck_radius;
  q[ts::kArea] = b.area;
  q[ts::kEnergy] = b.energy;
  q[ts::kMuVwAx] = b.mu_Vw.axial;
  q[ts::kMuSswAx] = b.mu_Ssw.axial;
  q[ts::kMuSswTr] = b.mu_Ssw.transverse;
  q[ts::kMuSawAx] = b.mu_Saw.axial;
  q[ts::kMuSawTr] = b.mu_Saw.transverse;
  q[ts::kMuGammaAx] = b.mu_Gamma.axial;
  q[ts::kMuGammaTr] = b.mu_Gamma.transverse;
  q[ts::kIdentityResidual] = b.identity_residual;
}

bool finite(const BridgeProperties& b) {
  for (double v : {b.gap, b.volume, b.force, b.delta1_deg, b.delta2_deg, b.neck_radius, b.area, b.energy,
                   b.mu_Vw.axial, b.mu_Ssw.axial, b.mu_Ssw.transverse, b.mu_Saw.axial, b.mu_Saw.transverse,
                   b.mu_Gamma.axial, b.mu_Gamma.transverse, b.identity_residual})
    if (!std::isfinite(v)) return false;
  return true;
}

// Stable-branch bridge at gap g: delta1 in (lo, hi_limit] with gap(delta1) = g, gap decreasing
// there. Safeguarded Newton (bracket [lo, hi], bisection when Newton leaves it).
std::optional<BridgeSolution> solve_at_gap(const BridgeSolver& sol, double g, double lo, double hi_limit,
                                           double guess, double ftol, std::size_t& solves) {
  double hi = hi_limit;
  bool hi_known = false;  // f(hi) <= 0 established
  double x = std::clamp(guess, lo + 0.25 * (hi - lo) * 1e-6, hi);
  if (!(x > lo)) x = 0.5 * (lo + hi);
  std::optional<BridgeSolution> best;
  for (int it = 0; it < 80; ++it) {
    BridgeSolution s;
    try {
      s = sol.solve(x);
      ++solves;
    } catch (const std::exception&) {
      ++solves;
      // Inadmissible or failed: pull the upper end in.
      hi = x;
      hi_known = false;
      x = 0.5 * (lo + hi);
      continue;
    }
    const double f = s.properties.gap - g;
    if (std::abs(f) <= ftol) return s;
    if (f > 0) {
      lo = x;
    } else {
      hi = x;
      hi_known = true;
      best = s;
    }
    if (hi - lo <= 1e-14 * std::max(1.0, hi)) {
      if (hi_known && best && std::abs(best->properties.gap - g) <= 1e3 * ftol) return best;
      if (!hi_known && x >= hi_limit) return std::nullopt;
      if (!hi_known) {  // converged onto the admissible limit from below: root beyond it?
        if (x < hi_limit) {
          x = hi_limit;
          hi = hi_limit;
          continue;
        }
        return std::nullopt;
      }
      return best;
    }
    double xn = s.dgap_ddelta1 < 0 ? x - f / s.dgap_ddelta1 : std::nan("");
    if (!(xn > lo && xn < hi) || (!hi_known && xn >= hi)) xn = 0.5 * (lo + hi);
    if (!hi_known && x == hi_limit && f > 0) return std::nullopt;  // even the limit is above g
    x = xn;
  }
  return std::nullopt;
}

}  // namespace

CurveSolution solve_curve(const BridgeParameters& par, double rel_tol, std::span<const double> s_nodes,
                          std::span<const double> fold_band, std::size_t* solves_out) {
  constexpr std::size_t nq = ts::kNumQuantities;
  const std::size_t ns = s_nodes.size(), nb = fold_band.size();
  CurveSolution out;
  out.n_s = ns;
  out.values.assign((ns + nb) * nq, 0.0);
  out.valid.assign(ns + nb, 0);
  out.band_gap.assign(nb, 0.0);
  std::size_t solves = 0;
  auto where = [&] { return fmt::format("curve u*={:.6g} theta={:.6g} r={:.6g}", par.ustar, par.theta_deg, par.r); };
  auto fail_all = [&](const std::string& why) {
    out.status = int(ts::CurveStatus::kFailed);
    out.rupture_gap = 0.0;
    out.min_gap = 0.0;
    std::fill(out.values.begin(), out.values.end(), 0.0);
    std::fill(out.valid.begin(), out.valid.end(), 0);
    out.problem = where() + ": " + why;
    if (solves_out) *solves_out += solves;
    return out;
  };
  auto put = [&](std::size_t k, const BridgeSolution& bs, double ddelta_ds, double d_r) {
    BridgeProperties bp = bs.properties;
    bp.rupture_gap = d_r;
    double* v = &out.values[k * nq];
    store_values(v, bp);
    v[ts::kDForceDs] = bs.dforce_ddelta1 * ddelta_ds;
    v[ts::kDVolumeDs] = bs.dvolume_ddelta1 * ddelta_ds;
    out.valid[k] = 1;
  };
  try {
    BridgeFamily fam(par, SolverAccuracy{rel_tol});
    const BridgeSolver& sol = fam.solver();
    const double d_r = fam.rupture_gap(), d_min = fam.reaches_contact() ? 0.0 : fam.min_gap();
    const double delta_r = fam.rupture_delta1(), delta_max = fam.branch_end_delta1();
    if (!(std::isfinite(d_r) && d_r > d_min && d_min >= 0))
      return fail_all(fmt::format("rupture gap {} not above min gap {}", d_r, d_min));
    const double range = d_r - d_min;
    out.rupture_gap = d_r;
    out.min_gap = d_min;
    out.status = int(fam.reaches_contact() ? ts::CurveStatus::kOk : ts::CurveStatus::kEndsAboveContact);

    // Fold: the bridge, and d delta1/ds there from the second derivative of the gap.
    BridgeSolution fold = sol.solve(delta_r);
    ++solves;
    // Central differences of the exact d gap/d delta1 at steps h and h/2, Richardson-extrapolated
    // (error O(h^4)). h scales with the fold's own filling angle: the gap varies on that scale, and
    // a fixed step is coarse for the tiny bridges of large u* (a relative error of ~1e-3 in
    // d delta1/ds at u* 5000, theta 64 deg with h = 1e-4 rad, which the first s cell carries).
    const double h = kFoldStep * std::min(delta_r, delta_max - delta_r);
    auto central = [&](double step) {
      const BridgeSolution a = sol.solve(delta_r - step), b = sol.solve(delta_r + step);
      solves += 2;
      return (b.dgap_ddelta1 - a.dgap_ddelta1) / (2.0 * step);
    };
    const double d2h = central(h), d2 = (4.0 * central(0.5 * h) - d2h) / 3.0;
    if (!(d2 < 0)) return fail_all(fmt::format("second derivative of the gap at the fold is {} (not < 0)", d2));
    const double ddelta_ds0 = std::sqrt(2.0 * range / -d2);

    std::vector<double> deltas(ns, 0.0), slopes(ns, 0.0);  // delta1 and d delta1/ds per node
    std::string problem;
    // Gap tolerance of a node: 1e-10 of the curve's gap range moves s by <= 1e-9 even at the first
    // node off the fold, far below the interpolation error.
    const double ftol = 1e-10 * range + 1e-16;
    for (std::size_t j = 0; j < ns; ++j) {
      const double s = s_nodes[j];
      const double g = j + 1 == ns ? d_min : ts::gap_from_s(s, d_r, d_min);
      BridgeSolution bs{};
      bool have = false;
      double ddelta_ds = 0.0;
      if (j == 0) {
        bs = fold;
        have = true;
        ddelta_ds = ddelta_ds0;
      } else {
        // Start: delta1(s) extrapolated from the previous nodes with their exact d delta1/ds
        // (cubic Hermite through nodes j-2, j-1 evaluated one step on: O(h^4)).
        double guess;
        if (j == 1) {
          guess = delta_r + ddelta_ds0 * s;
        } else {
          const double hs = s_nodes[j - 1] - s_nodes[j - 2];
          guess = 5.0 * deltas[j - 2] + 2.0 * hs * slopes[j - 2] - 4.0 * deltas[j - 1] + 4.0 * hs * slopes[j - 1];
          if (!(guess > deltas[j - 1])) guess = deltas[j - 1] + hs * slopes[j - 1];
        }
        if (j + 1 == ns && !fam.reaches_contact()) {  // the branch's end above contact
          bs = sol.solve(delta_max);
          have = true;
          ++solves;
        } else if (auto found = solve_at_gap(sol, g, deltas[j - 1], delta_max, guess, ftol, solves)) {
          bs = *found;
          have = true;
        }
        if (!have) {  // fall back on the family's own root finder
          if (auto pb = fam.stable_at_gap(g)) {
            bs = sol.solve(pb->delta1_deg * std::numbers::pi / 180.0);
            have = true;
            ++solves;
          }
        }
        if (have) {
          if (!(bs.dgap_ddelta1 < 0)) {
            problem += fmt::format(" node {} (gap {:.6g}): d gap/d delta1 = {} not < 0;", j, g, bs.dgap_ddelta1);
            have = false;
          } else {
            ddelta_ds = -2.0 * range * s / bs.dgap_ddelta1;
          }
        }
      }
      if (!have || !finite(bs.properties) || !std::isfinite(ddelta_ds)) {
        if (problem.empty() || !have) problem += fmt::format(" node {} (gap {:.6g}): no stable bridge found;", j, g);
        deltas[j] = j ? deltas[j - 1] : delta_r;
        slopes[j] = j ? slopes[j - 1] : ddelta_ds0;
        continue;
      }
      put(j, bs, ddelta_ds, d_r);
      deltas[j] = bs.delta1_rad;
      slopes[j] = ddelta_ds;
    }
    // Near-fold points d = d_rupt (1 - rho), between the fold and the first node off it.
    for (std::size_t k = 0; k < nb; ++k) {
      const double g = d_r * (1.0 - fold_band[k]);
      out.band_gap[k] = g;
      if (!(g > d_min)) continue;
      const double sb = std::sqrt((d_r - g) / range);
      std::optional<BridgeSolution> bs = solve_at_gap(sol, g, delta_r, delta_max, delta_r + ddelta_ds0 * sb, ftol, solves);
      if (!bs) bs = fam.stable_solution_at_gap(g);
      if (bs && finite(bs->properties) && bs->dgap_ddelta1 < 0) put(ns + k, *bs, -2.0 * range * sb / bs->dgap_ddelta1, d_r);
      else problem += fmt::format(" near-fold point {} (gap {:.6g}): no stable bridge found;", k, g);
    }
    if (solves_out) *solves_out += solves;
    if (!problem.empty()) {
      out.status = int(ts::CurveStatus::kFailed);
      out.problem = where() + ":" + problem;
    }
    return out;
  } catch (const std::exception& e) {
    return fail_all(std::string("solver error: ") + e.what());
  }
}

void store_curve(TableData& t, std::size_t iu, std::size_t it, std::size_t ir, const CurveSolution& c,
                 std::size_t stride) {
  constexpr std::size_t nq = ts::kNumQuantities;
  const std::size_t ci = t.curve_index(iu, it, ir), ng = t.n_gap();
  t.rupture_gap[ci] = c.rupture_gap;
  t.min_gap[ci] = c.min_gap;
  t.status[ci] = c.status;
  for (std::size_t j = 0; j < ng; ++j) {
    const std::size_t k = j * stride, p = ci * ng + j;
    for (std::size_t q = 0; q < nq; ++q) t.bridge[q][p] = c.values[k * nq + q];
    t.valid[p] = c.valid[k];
  }
}

std::string generate_curve(TableData& t, std::size_t iu, std::size_t it, std::size_t ir, double rel_tol,
                           std::size_t* solves_out) {
  const CurveSolution c = solve_curve({t.r[ir], t.theta_deg[it], t.ustar[iu]}, rel_tol, t.s, {}, solves_out);
  store_curve(t, iu, it, ir, c, 1);
  return c.problem;
}

namespace {

// Progress bar on stderr for one batch of curves (throttled; one line per decile when not a tty).
class Progress {
 public:
  Progress(bool on, std::string label) : on_(on), label_(std::move(label)), tty_(isatty(fileno(stderr))) {}
  void operator()(std::size_t d, std::size_t n) {
    if (!on_ || n == 0) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const bool final = d == n;
    const long decile = long(d * 10 / n);
    if (final && final_printed_) return;
    if (!final && tty_ && el - last_print_ < 0.2) return;
    if (!tty_ && decile == last_decile_ && !final) return;
    last_print_ = el;
    last_decile_ = decile;
    final_printed_ = final;
    const int width = 40, fill = int(double(width) * double(d) / double(n));
    const double eta = d ? el * double(n - d) / double(d) : 0.0;
    std::fprintf(stderr, "%s%s [%s%s] %3d%% %zu/%zu curves  %.1f s  ETA %.0f s%s", tty_ ? "\r" : "", label_.c_str(),
                 std::string(std::size_t(fill), '#').c_str(), std::string(std::size_t(width - fill), '.').c_str(),
                 int(100.0 * double(d) / double(n)), d, n, el, eta, (final || !tty_) ? "\n" : "");
    std::fflush(stderr);
  }

 private:
  bool on_;
  std::string label_;
  bool tty_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  double last_print_ = -1.0;
  long last_decile_ = -1;
  bool final_printed_ = false;
};

// The next round's nodes of one axis (coordinate: theta, or log u*, log r), by equidistribution.
// Cell i of the current axis has error ratio rho_i (its worst error over the refined quantities
// and the nodes of the other axes, over the axis' share of the tolerance). The 6-point Lagrange
// error falls as h^6, so the cell wants (rho_i / cell_target)^(1/6) cells of the next axis in
// its place, at most 4 and at least 1/2 (the h^6 model is trusted over a factor of 2 to 4 only).
// cell_target is kDesignTarget after a certificate, kEstimateTarget after an estimate, times the
// share kappa of generate_table. The node density is graded (neighbouring densities within
// kMaxGrading: a stencil over cells of very different sizes loses its order) and the nodes are
// placed at equal steps of its integral.
// The ends of the axis stay. The nodes move (the axis is designed again, not subdivided), so a
// grid converges to about the fewest nodes its error allows rather than doubling cells.
constexpr double kDesignTarget = 0.7;
constexpr double kEstimateTarget = 0.5;  // an estimate may miss the worst of the nodes it skips
constexpr double kMaxGrading = 2.0;
std::vector<double> design_axis(const std::vector<double>& axis, bool log_coord, const std::vector<double>& cells,
                                double cell_target) {
  const std::size_t nc = cells.size();
  if (nc == 0) return axis;
  std::vector<double> x(axis.size());
  for (std::size_t i = 0; i < axis.size(); ++i) x[i] = log_coord ? std::log(axis[i]) : axis[i];
  std::vector<double> density(nc);  // next cells per unit coordinate
  for (std::size_t i = 0; i < nc; ++i) {
    const double f = std::clamp(std::pow(std::max(cells[i], 1e-300) / cell_target, 1.0 / 6.0), 0.5, 4.0);
    density[i] = f / (x[i + 1] - x[i]);
  }
  for (bool changed = true; changed;) {  // grading: raise a density below its neighbour's / kMaxGrading
    changed = false;
    for (std::size_t i = 0; i + 1 < nc; ++i) {
      if (density[i] < density[i + 1] / kMaxGrading) density[i] = density[i + 1] / kMaxGrading, changed = true;
      if (density[i + 1] < density[i] / kMaxGrading) density[i + 1] = density[i] / kMaxGrading, changed = true;
    }
  }
  std::vector<double> cum(nc + 1, 0.0);  // integral of the density up to node i
  for (std::size_t i = 0; i < nc; ++i) cum[i + 1] = cum[i] + density[i] * (x[i + 1] - x[i]);
  const std::size_t n_cells = std::max<std::size_t>(1, std::size_t(std::ceil(cum[nc] - 1e-9)));
  std::vector<double> out(n_cells + 1);
  out.front() = axis.front();
  out.back() = axis.back();
  for (std::size_t j = 1; j < n_cells; ++j) {
    const double target = cum[nc] * double(j) / double(n_cells);
    const std::size_t i = std::size_t(std::upper_bound(cum.begin(), cum.end(), target) - cum.begin()) - 1;
    const std::size_t ic = std::min(i, nc - 1);
    const double xi = x[ic] + (target - cum[ic]) / density[ic];
    out[j] = log_coord ? std::exp(xi) : xi;
  }
  return out;
}

}  // namespace

TableData generate_table(const TableSpec& spec, const GenerateOptions& opt, GenerateSummary& sum) {
  namespace cf = certificate;
  TableMetadata meta;
  meta.material = spec.material;
  meta.surface_tension = spec.surface_tension;
  meta.rel_tol = spec.rel_tol;
  meta.spec_toml = spec.text;
  meta.generator_version = std::string("munsat-tablegen ") + MUNSAT_VERSION;
  meta.derivatives =
      "dforce_ds, dvolume_ds = dX/d delta1 (exact, solver sensitivities) * d delta1/ds, "
      "d delta1/ds = -2 (d_rupt - d_min) s / (d gap/d delta1); at s = 0 from central differences of "
      "d gap/d delta1 at h and h/2, h = 0.02 min(delta1_rupt, delta1_max - delta1_rupt), Richardson-extrapolated";

  const double tol = opt.tolerance > 0 ? opt.tolerance : spec.tolerance;
  const bool adaptive = tol > 0;
  std::vector<int> refined;  // quantities the tolerance applies to
  for (const auto& name : opt.tolerance_quantities.empty() ? spec.tolerance_quantities : opt.tolerance_quantities)
    refined.push_back(cf::quantity_index(name));
  if (refined.empty())
    for (std::size_t q = 0; q < cf::kNumQuantities; ++q) refined.push_back(int(q));

  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  sum = GenerateSummary{};
  sum.threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  const auto t0 = std::chrono::steady_clock::now();

  Grid g{spec.theta_deg, spec.ustar, spec.r};
  std::size_t n_gap = std::size_t(spec.n_gap);
  auto store = std::make_unique<CurveStore>(spec.rel_tol, n_gap, opt.certify);
  std::size_t solves_before = 0;  // solves of the earlier rounds' stores
  TableData t;
  Certification c;
  std::vector<std::string> problems;
  for (int round = 1;; ++round) {
    sum.rounds = round;
    {
      // The grid in memory (kNumQuantities doubles and a validity byte per point, the per-curve
      // arrays), then twice more while it is written (the in-memory HDF5 file and its image).
      const double curves = double(g.curves()), points = curves * double(n_gap);
      const double bytes = 3.0 * points * (8.0 * double(table_schema::kNumQuantities) + 1.0) + curves * 64.0;
      check_memory("grid", fmt::format("u* {} x theta {} x r {} x gap {}", g.ustar.size(), g.theta_deg.size(),
                                       g.r.size(), n_gap), bytes, "this table grid");
    }
    std::vector<CurveKey> nodes;
    for (double th : g.theta_deg)
      for (double u : g.ustar)
        for (double r : g.r) nodes.push_back({th, u, r});
    Progress p1(opt.progress, fmt::format("round {}: table", round));
    store->solve(nodes, CurveStore::Kind::kNode, std::ref(p1));
    problems.clear();
    t = assemble_table(g, *store, meta, problems);
    if (!opt.certify) break;
    // Each axis with more than one node (and the gap axis) gets an equal share of the tolerance,
    // so that the certified error (their sum) stays below it.
    const std::size_t active = 1 + (g.theta_deg.size() > 1) + (g.ustar.size() > 1) + (g.r.size() > 1);
    TableCertificate::PerQuantity weight{};
    if (adaptive)
      for (int q : refined) weight[std::size_t(q)] = double(active) / tol;
    auto meets = [&](const TableCertificate& cert) {
      const auto bound = cert.bound();
      bool ok = true;
      for (int q : refined) ok = ok && bound[std::size_t(q)] <= tol;
      return ok;
    };
    auto report = [&](const char* what, const char* note) {
      if (opt.progress)
        std::fprintf(stderr, "round %d: grid u* %zu x theta %zu x r %zu x gap %zu, %s %s%s\n", round, g.ustar.size(),
                     g.theta_deg.size(), g.r.size(), n_gap, what, certificate_text(c.cert.bound()).c_str(), note);
    };
    // An adaptive round first estimates its error on every other node of each axis (a quarter of
    // the check curves). The estimate's errors are at most the certificate's, so a round it fails
    // is designed anew from it without the full certificate; one it passes is certified in full.
    bool estimated = false;
    if (adaptive) {
      const GridSample sample = every_other(g);
      if (sample.skips_nodes()) {
        Progress pe(opt.progress, fmt::format("round {}: estimate", round));
        store->solve(check_keys(g, sample), CurveStore::Kind::kCheck, std::ref(pe));
        c = certify(t, g, *store, weight, sample);
        estimated = c.cert.present && !meets(c.cert);
        if (estimated) report("estimated", " (every other node)");
      }
    }
    if (!estimated) {
      Progress p2(opt.progress, fmt::format("round {}: checks", round));
      store->solve(check_keys(g), CurveStore::Kind::kCheck, std::ref(p2));
      c = certify(t, g, *store, weight);
      if (!adaptive || !c.cert.present) break;
      report("certified", "");
      if (meets(c.cert)) break;
    }
    // The worst box holds the worst cells of some axes only: the design lets each axis' cells err
    // by the ratio of the sum of the axes' worsts to the worst box (at most the number of axes),
    // so that the worst box, not that sum, is aimed at the target.
    double share = double(active);
    {
      const auto bound = c.cert.bound(), sum_of_worsts = c.cert.axis_sum();
      for (int q : refined)
        if (bound[std::size_t(q)] > 0) share = std::min(share, sum_of_worsts[std::size_t(q)] / bound[std::size_t(q)]);
      share = std::max(share, 1.0);
    }
    // A design from an estimate aims lower: the estimate misses the worst of the nodes it skips.
    const double target = (estimated ? kEstimateTarget : kDesignTarget) * share;
    if (opt.progress) std::fprintf(stderr, "round %d: cells designed to %.3g of their share\n", round, target);
    Grid next = g;
    next.theta_deg = design_axis(g.theta_deg, false, c.cells[0], target);
    next.ustar = design_axis(g.ustar, true, c.cells[1], target);
    next.r = design_axis(g.r, true, c.cells[2], target);
    const bool moved = next.theta_deg != g.theta_deg || next.ustar != g.ustar || next.r != g.r;
    std::size_t next_gap = n_gap;
    if (c.gap_ratio > share) {
      // Cubic Hermite in s: error ~ h^4; designed to the same target. Every curve is solved again.
      const double f = std::pow(c.gap_ratio / target, 0.25);
      next_gap = std::min<std::size_t>(2000, std::max(std::size_t(std::ceil(double(n_gap - 1) * f)) + 1, n_gap + 2));
    }
    if ((!moved && next_gap == n_gap) || next.curves() > spec.max_curves) {
      c.cert.converged = false;
      if (next.curves() > spec.max_curves)
        problems.push_back(fmt::format("adaptive grid stopped: the next round would have {} curves > adapt.max_curves = {}",
                                       next.curves(), spec.max_curves));
      if (estimated) {  // the table is still certified in full
        store->solve(check_keys(g), CurveStore::Kind::kCheck, {});
        c = certify(t, g, *store, weight);
        c.cert.converged = false;
      }
      break;
    }
    // The nodes moved: this round's curves are dropped (only the axes' ends would recur).
    n_gap = next_gap;
    solves_before += store->solves();
    sum.check_curves += store->size();
    store = std::make_unique<CurveStore>(spec.rel_tol, n_gap);
    g = std::move(next);
  }
  if (adaptive && c.cert.present) {
    c.cert.tolerance = tol;
    for (int q : refined) c.cert.tolerance_quantities.emplace_back(cf::kQuantityNames[std::size_t(q)]);
    const auto bound = c.cert.bound();
    bool ok = true;
    for (int q : refined) ok = ok && bound[std::size_t(q)] <= tol;
    c.cert.converged = ok && c.cert.converged;
  }
  if (c.cert.present) t.cert = c.cert;
  if (!c.failure.empty()) problems.push_back("not certified: " + c.failure);
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sum.curves = t.n_curves();
  sum.check_curves += store->size() - t.n_curves();
  sum.solves = solves_before + store->solves();
  for (std::size_t ci = 0; ci < t.n_curves(); ++ci)
    if (t.status[ci] == int(ts::CurveStatus::kEndsAboveContact)) ++sum.curves_above_contact;
  sum.problem_curves = problems.size();
  for (std::size_t i = 0; i < problems.size() && i < 50; ++i) sum.problems.push_back(problems[i]);
  for (std::size_t p = 0; p < t.valid.size(); ++p) {
    if (t.valid[p]) {
      ++sum.bridges;
      sum.worst_identity_residual = std::max(sum.worst_identity_residual, t.bridge[ts::kIdentityResidual][p]);
    } else {
      ++sum.invalid_points;
    }
  }
  t.meta.worst_identity_residual = sum.worst_identity_residual;
  return t;
}

}  // namespace munsat::tablegen
