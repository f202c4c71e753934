// lookup_accuracy: lookup vs the direct Laplace-Young solve at random off-grid points of a
// table's domain (or a sub-box), for both interpolation schemes, plus the closed forms users
// pick instead (closed_forms.hpp) on the same points, and the time per evaluation of each.
// Prints one JSON object (bench/lookup/chart.py collects them).
//
//   lookup_accuracy --table FILE.h5 [--families 200] [--gaps 6] [--seed 1] [--threads 2]
//                   [--theta-min A --theta-max B --ustar-min .. --ustar-max .. --r-min .. --r-max ..]
//
// Sampling: theta uniform, log u* and log r uniform in the box (10 % of samples pinned to each
// end of the u* and r ranges); per family: the gap at contact (or d_min), one within 1 % of the
// direct d_rupt, one within 0.1 % of it, and the rest uniform in [0, d_rupt). Statistics are
// given over all points and per band (uniform_and_contact, last_1pct, last_0.1pct).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/lookup/closed_forms.hpp"
#include "common/table_lookup.hpp"
#include "bench/lookup/family_sampling.hpp"
#include "common/table_reader.hpp"
#include "tablegen/bridge_family.hpp"

using namespace munsat;

namespace {

struct Sample {
  double theta, ustar, r, gap;
  double force, volume;  // direct
  int band = 0;  // 0: uniform / contact, 1: last 1 % before rupture, 2: last 0.1 %
};

struct Stats {
  double worst_f = 0, worst_v = 0, sum_f2 = 0, sum_v2 = 0;
  std::size_t n = 0, rupture_mismatch = 0;
  nlohmann::json worst_f_at;
  void add(const Sample& s, double f, double v) {
    const double ef = std::abs(f - s.force) / std::abs(s.force), ev = std::abs(v - s.volume) / std::abs(s.volume);
    if (ef > worst_f) {
      worst_f = ef;
      worst_f_at = {{"theta", s.theta}, {"ustar", s.ustar}, {"r", s.r}, {"gap", s.gap}, {"direct", s.force}, {"value", f}};
    }
    worst_v = std::max(worst_v, ev);
    sum_f2 += ef * ef;
    sum_v2 += ev * ev;
    ++n;
  }
  nlohmann::json json() const {
    return {{"worst_force", worst_f}, {"worst_volume", worst_v}, {"rms_force", n ? std::sqrt(sum_f2 / double(n)) : 0.0},
            {"rms_volume", n ? std::sqrt(sum_v2 / double(n)) : 0.0}, {"points", n},
            {"rupture_mismatch", rupture_mismatch}, {"worst_force_at", worst_f_at}};
  }
};

using bench::arg;
using bench::sarg;

template <class F>
double time_ns(F&& f, std::size_t n) {
  const auto t0 = std::chrono::steady_clock::now();
  volatile double sink = 0;
  double acc = 0;
  for (std::size_t i = 0; i < n; ++i) acc += f(i);
  sink = acc;
  (void)sink;
  return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / double(n);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = sarg(argc, argv, "--table", "");
  if (path.empty()) {
    std::fprintf(stderr, "usage: lookup_accuracy --table FILE.h5 [--families N] [--gaps K] [--seed S]\n");
    return 2;
  }
  try {
    const TableData table = read_table(path);
    const std::size_t gaps = std::size_t(arg(argc, argv, "--gaps", 6));
    const int threads = int(arg(argc, argv, "--threads", 2));

        const bench::FamilySample sample = bench::sample_families(argc, argv, table, gaps);
    const auto& fams = sample.fams;
    const std::size_t families = fams.size();
    // Direct solves (parallel over families; each writes its own slots).
    std::vector<std::vector<Sample>> per(families);
    std::vector<double> t_direct(families, 0.0);
    omp_set_num_threads(threads);
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t i = 0; i < families; ++i) {
      const bench::SampledFamily& f = fams[i];
      tablegen::BridgeFamily fam({f.r, f.theta, f.ustar}, tablegen::SolverAccuracy{1e-11});
      const double dr = fam.rupture_gap(), dm = fam.min_gap();
      for (std::size_t k = 0; k < gaps; ++k) {
        double g;
        int band = 0;
        if (k == 0) g = dm;
        else if (k == 1) { g = dr * (1.0 - 0.01 * f.u[k]); band = 1; }
        else if (k == 2) { g = dr * (1.0 - 1e-3 * f.u[k]); band = 2; }
        else g = dm + (dr - dm) * f.u[k];
        const auto t0 = std::chrono::steady_clock::now();
        auto b = fam.stable_at_gap(g);
        t_direct[i] += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
        if (!b) continue;
        per[i].push_back({f.theta, f.ustar, f.r, g, b->force, b->volume, band});
      }
    }
    std::vector<Sample> samples;
    double direct_ns = 0;
    for (std::size_t i = 0; i < families; ++i) {
      samples.insert(samples.end(), per[i].begin(), per[i].end());
      direct_ns += t_direct[i];
    }
    direct_ns /= double(std::max<std::size_t>(1, samples.size()));

    nlohmann::json out;
    out["table"] = path;
    out["grid"] = {{"n_ustar", table.n_u()}, {"n_theta", table.n_t()}, {"n_r", table.n_r()}, {"n_gap", table.n_gap()}};
    out["domain"] = {{"theta", {sample.tmin, sample.tmax}}, {"ustar", {sample.umin, sample.umax}}, {"r", {sample.rmin, sample.rmax}}};
    out["samples"] = samples.size();
    out["direct_ns_per_eval"] = direct_ns;

    for (auto m : {interp::Method::kLinear, interp::Method::kCubic}) {
      Stats st, st_rupt, st_rupt01, st_body;
      std::vector<std::shared_ptr<const PairCurve>> curves;
      std::vector<double> gs;
      for (const auto& s : samples) {
        SliceRequest req{s.theta, s.ustar, s.ustar, s.r, s.r, m};
        const auto sl = TableSlice::from_data(table, req);
        const auto c = sl->curve(s.r, s.ustar);
        if (c->ruptured(s.gap)) {
          ++st.rupture_mismatch;
          continue;
        }
        double f, v;
        c->force_volume_star(s.gap, f, v);
        st.add(s, f, v);
        if (s.band == 1) st_rupt.add(s, f, v);
        if (s.band == 2) st_rupt01.add(s, f, v);
        if (s.band == 0) st_body.add(s, f, v);
        curves.push_back(c);
        gs.push_back(s.gap);
      }
      // Time: DEM-shaped loop over the curves, each with a few gaps.
      const std::size_t nc = curves.size(), reps = 2000;
      std::vector<const PairCurve*> raw(nc);
      for (std::size_t i = 0; i < nc; ++i) raw[i] = curves[i].get();
      const double ns = time_ns([&](std::size_t i) {
        const std::size_t c = i % nc;
        return raw[c]->force_star(gs[c] * (0.999 - 1e-4 * double(i / nc % 8)));
      }, nc * reps);
      nlohmann::json j = st.json();
      j["last_1pct"] = st_rupt.json();
      j["last_0.1pct"] = st_rupt01.json();
      j["uniform_and_contact"] = st_body.json();
      j["ns_per_eval"] = ns;
      out[interp::method_name(m)] = j;
    }
    // Closed forms on the same points, with the direct V* as input; validity subsets.
    struct CF { const char* name; double (*f)(double, double, double, double); };
    for (CF cf : {CF{"willett_regression", bench::willett_regression}, CF{"willett_simple", bench::willett_simple},
                  CF{"rabinovich", bench::rabinovich}}) {
      Stats all, valid;
      for (const auto& s : samples) {
        const double th = s.theta * std::numbers::pi / 180.0;
        const double f = cf.f(s.r, th, s.volume, s.gap);
        const double R = bench::harmonic_radius(s.r), vr = s.volume / (R * R * R);
        bool in = false;
        if (cf.name == std::string("willett_regression")) in = s.theta <= 50 && vr >= 1e-5 && vr <= 0.1;
        if (cf.name == std::string("willett_simple")) in = s.theta <= 40 && vr <= 0.1;
        if (cf.name == std::string("rabinovich")) in = s.r <= 1.0 + 1e-9 && vr <= 0.1;
        if (!std::isfinite(f)) continue;
        all.add(s, f, s.volume);
        if (in) valid.add(s, f, s.volume);
      }
      const std::size_t n = samples.size();
      const double ns = time_ns([&](std::size_t i) {
        const Sample& s = samples[i % n];
        return cf.f(s.r, s.theta * 0.017453292519943295, s.volume, s.gap * (0.999 - 1e-4 * double(i / n % 8)));
      }, n * 2000);
      nlohmann::json j = all.json();
      j["within_validity"] = valid.json();
      j["ns_per_eval"] = ns;
      out[cf.name] = j;
    }
    // The direct solve itself at the table's tolerance (and a looser one) against the reference
    // (rel_tol 1e-11): its error and its time per stable_at_gap call (family built beforehand).
    for (double tol : {1e-8, table.meta.rel_tol > 0 ? table.meta.rel_tol : 1e-10}) {
      Stats st;
      double ns = 0;
      std::size_t calls = 0;
      const std::size_t nfam = std::min<std::size_t>(families, 60);
      for (std::size_t i = 0; i < nfam; ++i) {
        const bench::SampledFamily& f = fams[i];
        tablegen::BridgeFamily fam({f.r, f.theta, f.ustar}, tablegen::SolverAccuracy{tol});
        for (const Sample& s : per[i]) {
          const auto t0 = std::chrono::steady_clock::now();
          const auto b = fam.stable_at_gap(s.gap);
          ns += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
          ++calls;
          if (b) st.add(s, b->force, b->volume);
          else ++st.rupture_mismatch;
        }
      }
      nlohmann::json j = st.json();
      j["ns_per_eval"] = calls ? ns / double(calls) : 0.0;
      j["rel_tol"] = tol;
      out[tol == 1e-8 ? "direct_rel_tol_1e-8" : "direct_table_tol"] = j;
    }
    std::printf("%s\n", out.dump(2).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lookup_accuracy: %s\n", e.what());
    return 1;
  }
  return 0;
}
