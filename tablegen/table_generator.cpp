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

#include <fmt/format.h>

#include "common/memory_guard.hpp"
#include "tablegen/bridge_family.hpp"

namespace munsat::tablegen {

namespace ts = table_schema;

namespace {

void store(TableData& t, std::size_t p, const BridgeProperties& b) {
  auto& q = t.bridge;
  q[ts::kGap][p] = b.gap;
  q[ts::kVolume][p] = b.volume;
  q[ts::kForce][p] = b.force;
  q[ts::kDelta1][p] = b.delta1_deg;
  q[ts::kDelta2][p] = b.delta2_deg;
  q[ts::kNeckRadius][p] = b.neck_radius;
  q[ts::kArea][p] = b.area;
  q[ts::kEnergy][p] = b.energy;
  q[ts::kMuVwAx][p] = b.mu_Vw.axial;
  q[ts::kMuSswAx][p] = b.mu_Ssw.axial;
  q[ts::kMuSswTr][p] = b.mu_Ssw.transverse;
  q[ts::kMuSawAx][p] = b.mu_Saw.axial;
  q[ts::kMuSawTr][p] = b.mu_Saw.transverse;
  q[ts::kMuGammaAx][p] = b.mu_Gamma.axial;
  q[ts::kMuGammaTr][p] = b.mu_Gamma.transverse;
  q[ts::kIdentityResidual][p] = b.identity_residual;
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

std::string generate_curve(TableData& t, std::size_t iu, std::size_t it, std::size_t ir, double rel_tol,
                           std::size_t* solves_out) {
  const std::size_t c = t.curve_index(iu, it, ir), ng = t.n_gap();
  const BridgeParameters par{t.r[ir], t.theta_deg[it], t.ustar[iu]};
  std::size_t solves = 0;
  auto where = [&] { return fmt::format("curve u*={:.6g} theta={:.6g} r={:.6g}", par.ustar, par.theta_deg, par.r); };
  auto fail_all = [&](const std::string& why) {
    t.status[c] = int(ts::CurveStatus::kFailed);
    t.rupture_gap[c] = 0.0;
    t.min_gap[c] = 0.0;
    for (std::size_t j = 0; j < ng; ++j) {
      const std::size_t p = c * ng + j;
      for (auto& q : t.bridge) q[p] = 0.0;
      t.valid[p] = 0;
    }
    if (solves_out) *solves_out += solves;
    return where() + ": " + why;
  };
  try {
    BridgeFamily fam(par, SolverAccuracy{rel_tol});
    const BridgeSolver& sol = fam.solver();
    const double d_r = fam.rupture_gap(), d_min = fam.reaches_contact() ? 0.0 : fam.min_gap();
    const double delta_r = fam.rupture_delta1(), delta_max = fam.branch_end_delta1();
    if (!(std::isfinite(d_r) && d_r > d_min && d_min >= 0))
      return fail_all(fmt::format("rupture gap {} not above min gap {}", d_r, d_min));
    const double range = d_r - d_min;
    t.rupture_gap[c] = d_r;
    t.min_gap[c] = d_min;
    t.status[c] = int(fam.reaches_contact() ? ts::CurveStatus::kOk : ts::CurveStatus::kEndsAboveContact);

    // Fold: the bridge, and d delta1/ds there from the second derivative of the gap.
    BridgeSolution fold = sol.solve(delta_r);
    ++solves;
    const double h = std::min(1e-4, 0.5 * delta_r);
    const BridgeSolution a = sol.solve(delta_r - h), b = sol.solve(std::min(delta_r + h, delta_max));
    solves += 2;
    const double d2 = (b.dgap_ddelta1 - a.dgap_ddelta1) / (b.delta1_rad - a.delta1_rad);
    if (!(d2 < 0)) return fail_all(fmt::format("second derivative of the gap at the fold is {} (not < 0)", d2));
    const double ddelta_ds0 = std::sqrt(2.0 * range / -d2);

    std::vector<double> deltas(ng, 0.0), slopes(ng, 0.0);  // delta1 and d delta1/ds per node
    std::string problem;
    // Gap tolerance of a node: 1e-10 of the curve's gap range moves s by <= 1e-9 even at the first
    // node off the fold, far below the interpolation error.
    const double ftol = 1e-10 * range + 1e-16;
    for (std::size_t j = 0; j < ng; ++j) {
      const std::size_t p = c * ng + j;
      const double s = t.s[j];
      const double g = j + 1 == ng ? d_min : ts::gap_from_s(s, d_r, d_min);
      std::optional<BridgeSolution> bs;
      double ddelta_ds = 0.0;
      if (j == 0) {
        bs = fold;
        bs->properties.gap = fold.properties.gap;
        ddelta_ds = ddelta_ds0;
      } else {
        // Start: delta1(s) extrapolated from the previous nodes with their exact d delta1/ds
        // (cubic Hermite through nodes j-2, j-1 evaluated one step on: O(h^4)).
        double guess;
        if (j == 1) {
          guess = delta_r + ddelta_ds0 * s;
        } else {
          const double hs = t.s[j - 1] - t.s[j - 2];
          guess = 5.0 * deltas[j - 2] + 2.0 * hs * slopes[j - 2] - 4.0 * deltas[j - 1] + 4.0 * hs * slopes[j - 1];
          if (!(guess > deltas[j - 1])) guess = deltas[j - 1] + hs * slopes[j - 1];
        }
        if (j + 1 == ng && !fam.reaches_contact()) {  // the branch's end above contact
          bs = sol.solve(delta_max);
          ++solves;
        } else {
          bs = solve_at_gap(sol, g, deltas[j - 1], delta_max, guess, ftol, solves);
        }
        if (!bs) {  // fall back on the family's own root finder
          auto pb = fam.stable_at_gap(g);
          if (pb) {
            BridgeSolution fb = sol.solve(pb->delta1_deg * std::numbers::pi / 180.0);
            ++solves;
            bs = fb;
          }
        }
        if (bs) {
          if (!(bs->dgap_ddelta1 < 0)) {
            problem += fmt::format(" node {} (gap {:.6g}): d gap/d delta1 = {} not < 0;", j, g, bs->dgap_ddelta1);
            bs.reset();
          } else {
            ddelta_ds = -2.0 * range * s / bs->dgap_ddelta1;
          }
        }
      }
      if (!bs || !finite(bs->properties) || !std::isfinite(ddelta_ds)) {
        if (problem.empty() || !bs) problem += fmt::format(" node {} (gap {:.6g}): no stable bridge found;", j, g);
        for (auto& q : t.bridge) q[p] = 0.0;
        t.valid[p] = 0;
        deltas[j] = j ? deltas[j - 1] : delta_r;
        slopes[j] = j ? slopes[j - 1] : ddelta_ds0;
        continue;
      }
      BridgeProperties bp = bs->properties;
      bp.rupture_gap = d_r;
      store(t, p, bp);
      t.bridge[ts::kDForceDs][p] = bs->dforce_ddelta1 * ddelta_ds;
      t.bridge[ts::kDVolumeDs][p] = bs->dvolume_ddelta1 * ddelta_ds;
      t.valid[p] = 1;
      deltas[j] = bs->delta1_rad;
      slopes[j] = ddelta_ds;
    }
    if (solves_out) *solves_out += solves;
    if (!problem.empty()) {
      t.status[c] = int(ts::CurveStatus::kFailed);
      return where() + ":" + problem;
    }
    return {};
  } catch (const std::exception& e) {
    return fail_all(std::string("solver error: ") + e.what());
  }
}

TableData generate_table(const TableSpec& spec, const GenerateOptions& opt, GenerateSummary& sum) {
  TableData t;
  t.meta.material = spec.material;
  t.meta.surface_tension = spec.surface_tension;
  t.meta.rel_tol = spec.rel_tol;
  t.meta.spec_toml = spec.text;
  t.meta.generator_version = std::string("munsat-tablegen ") + MUNSAT_VERSION;
  t.meta.derivatives =
      "dforce_ds, dvolume_ds = dX/d delta1 (exact, solver sensitivities) * d delta1/ds, "
      "d delta1/ds = -2 (d_rupt - d_min) s / (d gap/d delta1); at s = 0 from a central difference "
      "(h = 1e-4 rad) of d gap/d delta1 (relative accuracy ~1e-8)";
  t.ustar = spec.ustar;
  t.theta_deg = spec.theta_deg;
  t.r = spec.r;
  t.s.resize(std::size_t(spec.n_gap));
  for (std::size_t j = 0; j < t.s.size(); ++j) t.s[j] = double(j) / double(t.s.size() - 1);
  t.s.back() = 1.0;
  {
    // The grid in memory (kNumQuantities doubles and a validity byte per point, the per-curve arrays),
    // then twice more while it is written (the in-memory HDF5 file and its image).
    const double points = double(t.n_u()) * double(t.n_t()) * double(t.n_r()) * double(t.n_gap());
    const double curves = double(t.n_u()) * double(t.n_t()) * double(t.n_r());
    const double bytes = 3.0 * points * (8.0 * double(table_schema::kNumQuantities) + 1.0) + curves * 64.0;
    check_memory("grid", fmt::format("u* {} x theta {} x r {} x gap {}", t.n_u(), t.n_t(), t.n_r(), t.n_gap()),
                 bytes, "this table grid");
  }
  t.allocate();

  const std::size_t nc = t.n_curves();
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  sum = GenerateSummary{};
  sum.curves = nc;
  sum.threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  std::vector<std::string> problems(nc);
  std::vector<std::size_t> solves(nc, 0);
  std::atomic<std::size_t> done{0};
  std::mutex print_mutex;
  const auto t0 = std::chrono::steady_clock::now();
  const bool tty = isatty(fileno(stderr));
  double last_print = -1.0;
  long last_decile = -1;
  auto progress = [&](bool final) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t d = done.load();
    const long decile = long(d * 10 / nc);
    if (!final && tty && el - last_print < 0.2) return;
    if (!final && !tty && decile == last_decile) return;
    if (final && !tty && decile == last_decile) return;
    last_print = el;
    last_decile = decile;
    const int width = 40, fill = int(double(width) * double(d) / double(nc));
    const double eta = d ? el * double(nc - d) / double(d) : 0.0;
    std::fprintf(stderr, "%s[%s%s] %3d%% %zu/%zu curves  %.1f s  ETA %.0f s%s", tty ? "\r" : "",
                 std::string(std::size_t(fill), '#').c_str(), std::string(std::size_t(width - fill), '.').c_str(),
                 int(100.0 * double(d) / double(nc)), d, nc, el, eta, (final || !tty) ? "\n" : "");
    std::fflush(stderr);
  };

#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t c = 0; c < nc; ++c) {
    const std::size_t ir = c % t.n_r(), it = (c / t.n_r()) % t.n_t(), iu = c / (t.n_r() * t.n_t());
    problems[c] = generate_curve(t, iu, it, ir, spec.rel_tol, &solves[c]);
    done.fetch_add(1);
    if (opt.progress) {
      std::unique_lock<std::mutex> lk(print_mutex, std::try_to_lock);
      if (lk.owns_lock()) progress(false);
    }
  }
  if (opt.progress) progress(true);
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  for (std::size_t c = 0; c < nc; ++c) {
    sum.solves += solves[c];
    if (t.status[c] == int(ts::CurveStatus::kEndsAboveContact)) ++sum.curves_above_contact;
    if (!problems[c].empty()) {
      ++sum.problem_curves;
      if (sum.problems.size() < 50) sum.problems.push_back(problems[c]);
    }
  }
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
