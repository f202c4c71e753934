// time_solver: times munsat's bridge solver at several tolerances on a sweep of bridges and
// compares each with a tight-tolerance reference. Driven by bench/solver/bench_solver.py.
//
//   time_solver INPUT.json > OUTPUT.json
//
// INPUT: {"tolerances": [1e-4, ...], "reference_tol": 1e-13, "min_seconds": 0.3, "trials": 3, "clock": "cpu",
//         "families": [{"r":, "theta_deg":, "ustar":, "delta1_deg": [...], "query_gaps": [...]}]}
// For each tolerance, two tasks on the same bridges:
//  - "delta1" mode (the task of YADE's solveLiqBridge): BridgeSolver::solve_delta1 at each delta1;
//  - "curve" mode (the task of YADE's solveLaplace_uc call: one (r, theta, u*) and its list of
//    delta1): a BridgeSolver built for the curve IN EVERY CALL, then solve_delta1_batch on the
//    family's delta1 list, exactly the list and count given (one CVODES integration per curve);
//    errors measured as in delta1 mode. Also timed: the same with the solvers built once outside
//    the timing ("seconds_per_bridge_curve_mode_reused"), the construction alone
//    ("seconds_per_solver_setup") and the location of the largest admissible delta1
//    ("seconds_per_max_delta1", which the batch does not need below 90 deg - theta/2);
//  - "gap" mode (the task of a table): BridgeFamily per (r, theta, u*) curve, then
//    stable_at_gap at each reference gap; the family's construction (rupture location) is timed
//    separately and also reported amortised over the curve's bridges of this sweep.
// Time per bridge = the best of `trials` runs of (elapsed / bridges), each run repeating the whole
// sweep until min_seconds have passed. Errors (relative, vs the reference at rel_tol
// reference_tol): gap at the same delta1; volume and force at the bridge's own gap (reference
// stable_at_gap there), i.e. how wrong the claimed (d*, V*, F*) is as a point of the curve.
// The reference is also evaluated at every family's "query_gaps" (YADE's gaps) and delta1s.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "tablegen/bridge_family.hpp"
#include "tablegen/bridge_solver.hpp"

namespace {

using munsat::BridgeProperties;
using munsat::tablegen::BridgeFamily;
using munsat::tablegen::BridgeParameters;
using munsat::tablegen::BridgeSolver;
using munsat::tablegen::SolverAccuracy;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kDeg = std::numbers::pi / 180.0;

struct Family {
  BridgeParameters p;
  std::vector<double> delta1_deg;
  std::vector<double> query_gaps;
};

// The clock: "cpu" (this process's CPU time, CLOCK_PROCESS_CPUTIME_ID: what the bench uses on both
// sides, so that other jobs on a shared machine do not count) or "wall" (steady_clock).
bool g_cpu_clock = false;
double now_seconds() {
  if (g_cpu_clock) {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

// Best of `trials` of the per-call time of `pass` (which performs `calls` calls), each trial
// repeating `pass` until min_seconds have elapsed.
template <class Pass>
double time_per_call(Pass&& pass, std::size_t calls, double min_seconds, int trials) {
  pass();  // warm-up
  double best = std::numeric_limits<double>::infinity();
  for (int t = 0; t < trials; ++t) {
    long reps = 0;
    const double t0 = now_seconds();
    double elapsed = 0.0;
    do {
      pass();
      ++reps;
      elapsed = now_seconds() - t0;
    } while (elapsed < min_seconds);
    best = std::min(best, elapsed / (static_cast<double>(reps) * static_cast<double>(calls)));
  }
  return best;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

json bridge_json(const BridgeProperties& b) {
  return json{{"gap", b.gap},         {"volume", b.volume},         {"force", b.force},
              {"delta1_deg", b.delta1_deg}, {"delta2_deg", b.delta2_deg}, {"energy", b.energy},
              {"identity_residual", b.identity_residual}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: time_solver INPUT.json > OUTPUT.json\n";
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::cerr << "time_solver: cannot read " << argv[1] << "\n";
    return 2;
  }
  const json input = json::parse(in);
  const auto tolerances = input.at("tolerances").get<std::vector<double>>();
  const double ref_tol = input.at("reference_tol").get<double>();
  const double min_seconds = input.value("min_seconds", 0.3);
  const int trials = input.value("trials", 3);
  g_cpu_clock = input.value("clock", std::string("wall")) == "cpu";

  std::vector<Family> families;
  for (const json& f : input.at("families")) {
    Family fam;
    fam.p.r = f.at("r").get<double>();
    fam.p.theta_deg = f.at("theta_deg").get<double>();
    fam.p.ustar = f.at("ustar").get<double>();
    fam.delta1_deg = f.at("delta1_deg").get<std::vector<double>>();
    fam.query_gaps = f.value("query_gaps", std::vector<double>{});
    families.push_back(std::move(fam));
  }
  std::size_t n_bridges = 0;
  for (const auto& f : families) n_bridges += f.delta1_deg.size();

  // ---- reference ----
  SolverAccuracy ref_acc;
  ref_acc.rel_tol = ref_tol;
  std::vector<BridgeSolver> ref_solvers;
  std::vector<BridgeFamily> ref_families;
  json ref_out = json::array();
  std::vector<std::vector<BridgeProperties>> ref_bridges(families.size());
  for (std::size_t i = 0; i < families.size(); ++i) {
    const Family& f = families[i];
    ref_solvers.emplace_back(f.p, ref_acc);
    ref_families.emplace_back(f.p, ref_acc);
    json fj{{"r", f.p.r}, {"theta_deg", f.p.theta_deg}, {"ustar", f.p.ustar},
            {"rupture_gap", ref_families.back().rupture_gap()},
            {"rupture_delta1_deg", ref_families.back().rupture_delta1() / kDeg}};
    json at_d1 = json::array(), at_q = json::array();
    for (double d1 : f.delta1_deg) {
      ref_bridges[i].push_back(ref_solvers.back().solve_delta1(d1 * kDeg));
      at_d1.push_back(bridge_json(ref_bridges[i].back()));
    }
    for (double g : f.query_gaps) {
      const auto b = ref_families.back().stable_at_gap(g);
      at_q.push_back(b ? bridge_json(*b) : json(nullptr));
    }
    fj["at_delta1"] = at_d1;
    fj["at_query_gaps"] = at_q;
    ref_out.push_back(fj);
  }
  auto ref_at_gap = [&](std::size_t i, double gap) -> std::optional<BridgeProperties> {
    return ref_families[i].stable_at_gap(gap);
  };

  // ---- each tolerance ----
  json runs = json::array();
  for (double tol : tolerances) {
    SolverAccuracy acc;
    acc.rel_tol = tol;
    std::vector<BridgeSolver> solvers;
    for (const auto& f : families) solvers.emplace_back(f.p, acc);

    // delta1 mode
    volatile double sink = 0.0;
    const double t_delta1 = time_per_call(
        [&] {
          for (std::size_t i = 0; i < families.size(); ++i)
            for (double d1 : families[i].delta1_deg) sink = sink + solvers[i].solve_delta1(d1 * kDeg).volume;
        },
        n_bridges, min_seconds, trials);
    // curve mode: one batched integration per family, over exactly that family's delta1 list
    std::vector<std::vector<double>> d1_rad(families.size());
    for (std::size_t i = 0; i < families.size(); ++i)
      for (double d1 : families[i].delta1_deg) d1_rad[i].push_back(d1 * kDeg);
    // (a call from scratch: the solver of the curve is built in the call, as YADE's call sets up its own)
    const double t_curve = time_per_call(
        [&] {
          for (std::size_t i = 0; i < families.size(); ++i)
            for (const BridgeProperties& b : BridgeSolver(families[i].p, acc).solve_delta1_batch(d1_rad[i]))
              sink = sink + b.volume;
        },
        n_bridges, min_seconds, trials);
    const double t_curve_reused = time_per_call(
        [&] {
          for (std::size_t i = 0; i < families.size(); ++i)
            for (const BridgeProperties& b : solvers[i].solve_delta1_batch(d1_rad[i])) sink = sink + b.volume;
        },
        n_bridges, min_seconds, trials);
    // the construction alone (validation; CVODES memory comes from the thread's pool), and the
    // location of the largest admissible delta1 (needed by families and by filling angles beyond
    // 90 deg - theta/2), per curve
    const double t_solver_setup = time_per_call(
        [&] {
          for (const auto& f : families) sink = sink + BridgeSolver(f.p, acc).parameters().r;
        },
        families.size(), min_seconds, trials);
    const double t_max_delta1 = time_per_call(
        [&] {
          for (const auto& f : families) sink = sink + BridgeSolver(f.p, acc).max_delta1();
        },
        families.size(), min_seconds, trials);
    // family construction (rupture location), per curve
    const double t_family = time_per_call(
        [&] {
          for (const auto& f : families) sink = sink + BridgeFamily(f.p, acc).rupture_gap();
        },
        families.size(), min_seconds, trials);
    std::vector<BridgeFamily> fams;
    for (const auto& f : families) fams.emplace_back(f.p, acc);
    // gap mode, at the reference gaps of the same bridges
    const double t_gap = time_per_call(
        [&] {
          for (std::size_t i = 0; i < families.size(); ++i)
            for (const auto& rb : ref_bridges[i]) {
              const auto b = fams[i].stable_at_gap(rb.gap);
              sink = sink + (b ? b->volume : 0.0);
            }
        },
        n_bridges, min_seconds, trials);

    // accuracy
    double worst_d1[3] = {0, 0, 0}, worst_gap[3] = {0, 0, 0}, worst_curve[3] = {0, 0, 0};  // gap, volume, force
    double worst_identity = 0.0, worst_identity_curve = 0.0;
    json bridges = json::array();
    for (std::size_t i = 0; i < families.size(); ++i) {
      const std::vector<BridgeProperties> curve = solvers[i].solve_delta1_batch(d1_rad[i]);
      for (std::size_t k = 0; k < families[i].delta1_deg.size(); ++k) {
        const BridgeProperties& rb = ref_bridges[i][k];
        const BridgeProperties b = solvers[i].solve_delta1(families[i].delta1_deg[k] * kDeg);
        const auto rg = ref_at_gap(i, b.gap);  // reference at this bridge's own gap
        const double e1[3] = {rel(b.gap, rb.gap), rg ? rel(b.volume, rg->volume) : NAN,
                              rg ? rel(b.force, rg->force) : NAN};
        worst_identity = std::max(worst_identity, b.identity_residual);
        // curve mode: the same error metric on the batch's bridge k
        const BridgeProperties& c = curve[k];
        const auto rc = ref_at_gap(i, c.gap);
        const double e3[3] = {rel(c.gap, rb.gap), rc ? rel(c.volume, rc->volume) : NAN,
                              rc ? rel(c.force, rc->force) : NAN};
        worst_identity_curve = std::max(worst_identity_curve, c.identity_residual);
        const auto g = fams[i].stable_at_gap(rb.gap);
        double e2[3] = {NAN, NAN, NAN};
        if (g) {
          const BridgeProperties back = ref_solvers[i].solve_delta1(g->delta1_deg * kDeg);
          e2[0] = rel(back.gap, rb.gap);  // the gap of the exact bridge with munsat's delta1
          e2[1] = rel(g->volume, rb.volume);
          e2[2] = rel(g->force, rb.force);
        }
        for (int q = 0; q < 3; ++q) {
          worst_d1[q] = std::isnan(e1[q]) ? INFINITY : std::max(worst_d1[q], e1[q]);
          worst_gap[q] = std::isnan(e2[q]) ? INFINITY : std::max(worst_gap[q], e2[q]);
          worst_curve[q] = std::isnan(e3[q]) ? INFINITY : std::max(worst_curve[q], e3[q]);
        }
        bridges.push_back(json{{"family", i},
                               {"delta1_deg", families[i].delta1_deg[k]},
                               {"delta1_mode", bridge_json(b)},
                               {"delta1_mode_rel_err", {e1[0], e1[1], e1[2]}},
                               {"curve_mode", bridge_json(c)},
                               {"curve_mode_rel_err", {e3[0], e3[1], e3[2]}},
                               {"gap_mode_rel_err", {e2[0], e2[1], e2[2]}}});
      }
    }
    runs.push_back(json{{"rel_tol", tol},
                        {"seconds_per_bridge_delta1_mode", t_delta1},
                        {"seconds_per_bridge_gap_mode", t_gap},
                        {"seconds_per_bridge_curve_mode", t_curve},
                        {"seconds_per_bridge_curve_mode_reused", t_curve_reused},
                        {"seconds_per_max_delta1", t_max_delta1},
                        {"worst_rel_err_curve_mode", {worst_curve[0], worst_curve[1], worst_curve[2]}},
                        {"worst_identity_residual_curve_mode", worst_identity_curve},
                        {"seconds_per_family", t_family},
                        {"seconds_per_solver_setup", t_solver_setup},
                        {"worst_rel_err_delta1_mode", {worst_d1[0], worst_d1[1], worst_d1[2]}},
                        {"worst_rel_err_gap_mode", {worst_gap[0], worst_gap[1], worst_gap[2]}},
                        {"worst_identity_residual", worst_identity},
                        {"bridges", bridges}});
    std::cerr << "time_solver: rel_tol " << tol << ": " << t_delta1 * 1e6 << " us/bridge (delta1), " << t_curve * 1e6
              << " us/bridge (curve), "
              << t_gap * 1e6 << " us/bridge (gap), " << t_family * 1e6 << " us/family\n";
  }
  std::cout << json{{"reference_tol", ref_tol}, {"bridges", n_bridges}, {"reference", ref_out}, {"runs", runs}}.dump(1)
            << "\n";
  return 0;
}
