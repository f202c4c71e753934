// certificate_check: does a table's certificate (/certificate, tables/README.md) hold at random
// points it was not built from? Random (theta, u*, r, gap) inside the table's domain, the lookup
// ("cubic") against the direct Laplace-Young solve (BridgeFamily at the table's solver
// tolerance), for every certified quantity; prints one JSON object with, per quantity, the worst
// error seen, the table's certified error and their ratio, and the worst ratio to the certified
// error of the slice each point's scene would read (TableSlice::certified_error).
//
//   certificate_check --table FILE.h5 [--points 2000] [--seed 2026] [--threads 2]
//
// Sampling (serial, from one seed; generation uses no random numbers): theta uniform, log u*
// and log r uniform over the table's axes; the gap uniform in [d_min, d_rupt) for 40 % of the
// points, uniform in s (gap = d_rupt - (d_rupt - d_min) s^2) for 30 %, and in the last 0.1 %
// before rupture (d_rupt (1 - 1e-3 U)) for 30 %. Errors as the certificate measures them
// (common/table_certificate.hpp). A point where one side has ruptured and the other not is
// counted under rupture_mismatch and checked against the certified d_rupt error.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/lookup/family_sampling.hpp"
#include "common/table_certificate.hpp"
#include "common/table_lookup.hpp"
#include "common/table_reader.hpp"
#include "tablegen/bridge_family.hpp"

using namespace munsat;
namespace cf = certificate;

namespace {

struct Point {
  double theta, ustar, r, u_gap;
  int band;  // 0 uniform in gap, 1 uniform in s, 2 last 0.1 %
};

struct Result {
  bool ok = false, mismatch = false, mismatch_within = false;
  double gap = 0;
  TableCertificate::PerQuantity err{}, local{};
};

}  // namespace

int main(int argc, char** argv) {
  const std::string path = bench::sarg(argc, argv, "--table", "");
  if (path.empty()) {
    std::fprintf(stderr, "usage: certificate_check --table FILE.h5 [--points N] [--seed S] [--threads T]\n");
    return 2;
  }
  try {
    const TableData table = read_table(path);
    if (!table.cert.present) throw std::runtime_error(path + " has no certificate");
    const std::size_t n = std::size_t(bench::arg(argc, argv, "--points", 2000));
    const unsigned seed = unsigned(bench::arg(argc, argv, "--seed", 2026));
    omp_set_num_threads(int(bench::arg(argc, argv, "--threads", 2)));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    const double t0 = table.theta_deg.front(), t1 = table.theta_deg.back();
    const double u0 = table.ustar.front(), u1 = table.ustar.back(), r0 = table.r.front(), r1 = table.r.back();
    std::vector<Point> pts(n);
    for (std::size_t i = 0; i < n; ++i) {
      Point& p = pts[i];
      p.theta = t0 + (t1 - t0) * U(rng);
      p.ustar = u0 * std::pow(u1 / u0, U(rng));
      p.r = r0 * std::pow(r1 / r0, U(rng));
      const double b = U(rng);
      p.band = b < 0.4 ? 0 : b < 0.7 ? 1 : 2;
      p.u_gap = U(rng);
    }
    const double rel_tol = table.meta.rel_tol > 0 ? table.meta.rel_tol : 1e-10;
    std::vector<Result> res(n);
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t i = 0; i < n; ++i) {
      const Point& p = pts[i];
      Result& out = res[i];
      tablegen::BridgeFamily fam({p.r, p.theta, p.ustar}, tablegen::SolverAccuracy{rel_tol});
      const double dr = fam.rupture_gap(), dm = fam.min_gap();
      const double g = p.band == 0 ? dm + (dr - dm) * p.u_gap
                     : p.band == 1 ? dr - (dr - dm) * p.u_gap * p.u_gap
                                   : dr * (1.0 - 1e-3 * p.u_gap);
      out.gap = g;
      const auto direct = fam.stable_at_gap(g);
      if (!direct) continue;
      SliceRequest req{p.theta, p.ustar, p.ustar, p.r, p.r, interp::Method::kCubic};
      const auto slice = TableSlice::from_data(table, req);
      const auto curve = slice->curve(p.r, p.ustar);
      out.local = slice->certified_error();
      const double er = std::abs(curve->rupture_gap - dr) / dr;
      if (curve->ruptured(g)) {
        out.mismatch = true;
        out.mismatch_within = er <= out.local[cf::kRupture];
      }
      const BridgeProperties l = curve->properties(g), &d = *direct;
      auto rel = [](double a, double b) { return std::abs(a - b) / std::abs(b); };
      const double scale = 2.0 * std::numbers::pi * d.force * (1.0 / p.r + 1.0 + g);
      out.err = {rel(l.force, d.force),
                 rel(l.volume, d.volume),
                 er,
                 rel(l.mu_Ssw.axial, d.mu_Ssw.axial),
                 rel(l.mu_Ssw.transverse, d.mu_Ssw.transverse),
                 rel(l.mu_Saw.axial, d.mu_Saw.axial),
                 rel(l.mu_Saw.transverse, d.mu_Saw.transverse),
                 std::abs(l.mu_Gamma.axial - d.mu_Gamma.axial) / scale,
                 std::abs(l.mu_Gamma.transverse - d.mu_Gamma.transverse) / scale};
      out.ok = true;
    }
    const auto bound = table.cert.bound();
    nlohmann::json j;
    j["table"] = path;
    j["seed"] = seed;
    j["grid"] = {{"n_ustar", table.n_u()}, {"n_theta", table.n_t()}, {"n_r", table.n_r()}, {"n_gap", table.n_gap()}};
    std::size_t used = 0, mismatch = 0, mismatch_outside = 0;
    std::array<std::size_t, 3> per_band{};
    std::array<TableCertificate::PerQuantity, 3> worst_band{};
    TableCertificate::PerQuantity worst{}, worst_local_ratio{}, sum2{};
    std::array<nlohmann::json, cf::kNumQuantities> where;
    for (std::size_t i = 0; i < n; ++i) {
      const Result& r = res[i];
      if (!r.ok) continue;
      ++used;
      ++per_band[std::size_t(pts[i].band)];
      if (r.mismatch) ++mismatch, mismatch_outside += r.mismatch_within ? 0 : 1;
      for (std::size_t q = 0; q < cf::kNumQuantities; ++q) {
        if (r.err[q] > worst[q])
          where[q] = {{"theta", pts[i].theta}, {"ustar", pts[i].ustar}, {"r", pts[i].r}, {"gap", r.gap}, {"band", pts[i].band}};
        worst[q] = std::max(worst[q], r.err[q]);
        worst_band[std::size_t(pts[i].band)][q] = std::max(worst_band[std::size_t(pts[i].band)][q], r.err[q]);
        sum2[q] += r.err[q] * r.err[q];
        if (r.local[q] > 0) worst_local_ratio[q] = std::max(worst_local_ratio[q], r.err[q] / r.local[q]);
      }
    }
    j["points"] = used;
    j["points_per_band"] = {{"uniform_gap", per_band[0]}, {"uniform_s", per_band[1]}, {"last_0.1pct", per_band[2]}};
    j["rupture_mismatch"] = mismatch;
    j["rupture_mismatch_beyond_certified_d_rupt"] = mismatch_outside;
    double worst_ratio = 0;
    for (std::size_t q = 0; q < cf::kNumQuantities; ++q) {
      const std::string name(cf::kQuantityNames[q]);
      const double ratio = bound[q] > 0 ? worst[q] / bound[q] : 0.0;
      worst_ratio = std::max(worst_ratio, ratio);
      j["quantities"][name] = {{"worst", worst[q]},
                               {"rms", used ? std::sqrt(sum2[q] / double(used)) : 0.0},
                               {"certified", bound[q]},
                               {"worst_over_certified", ratio},
                               {"worst_over_slice_certified", worst_local_ratio[q]},
                               {"worst_last_0.1pct", worst_band[2][q]},
                               {"worst_at", where[q]}};
    }
    j["worst_over_certified"] = worst_ratio;
    j["within_2x"] = worst_ratio <= 2.0;
    std::printf("%s\n", j.dump(2).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "certificate_check: %s\n", e.what());
    return 1;
  }
  return 0;
}
