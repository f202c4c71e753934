// tensor_accuracy: the lookup's Eq. 4 quantities (filling angles, mu_Vw = V*, mu_Ssw, mu_Saw,
// mu_Gamma) and F* against the direct Laplace-Young solve, and the per-bridge identity
//   u* (mu_Vw + mu_Ssw) + (mu_Saw + mu_Gamma) = [2 pi F* (1/r + 1 + d*), 0]
// evaluated with looked-up values (what the wet DEM's Eq. 4 vs Eq. 5 check measures, bridge by
// bridge). Each quantity's deviation is reported relative to itself (worst) and as its share of
// the identity (|u* dX| or |dX| over 2 pi F* l*, component by component); the identity residual
// is ||Eq.4 - Eq.5||_F / ||Eq.5||_F of the bridge (transverse component counted twice). Prints
// one JSON object.
//
//   tensor_accuracy --table FILE.h5 [--families 200] [--gaps 4] [--seed 1] [--threads 2]
//                   [--theta-min A --theta-max B --ustar-min .. --ustar-max .. --r-min .. --r-max ..]
//                   [--contact-only 1]
// Sampling as lookup_accuracy (theta uniform, log u*, log r uniform, 10 % pinned to each end of
// the u* and r ranges); per family the gap at contact, then (unless --contact-only) one within
// 0.1 % of d_rupt and the rest uniform in [0, d_rupt). The lookup slice is built per family.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/table_lookup.hpp"
#include "bench/lookup/family_sampling.hpp"
#include "common/table_reader.hpp"
#include "tablegen/bridge_family.hpp"

using namespace munsat;

namespace {

using bench::arg;
using bench::sarg;

struct Pt {
  double theta, ustar, r, gap;
  BridgeProperties direct, lookup;
};

}  // namespace

int main(int argc, char** argv) {
  const std::string path = sarg(argc, argv, "--table", "");
  if (path.empty()) {
    std::fprintf(stderr, "usage: tensor_accuracy --table FILE.h5 [--families N] [--gaps K] [--seed S]\n");
    return 2;
  }
  try {
    const TableData table = read_table(path);
    const std::size_t gaps = std::size_t(arg(argc, argv, "--gaps", 4));
    const bool contact_only = arg(argc, argv, "--contact-only", 0) != 0;
    const int threads = int(arg(argc, argv, "--threads", 2));
    const bench::FamilySample sample = bench::sample_families(argc, argv, table, gaps);
    const auto& fams = sample.fams;
    const std::size_t families = fams.size();
    std::vector<std::vector<Pt>> per(families);
    omp_set_num_threads(threads);
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t i = 0; i < families; ++i) {
      const bench::SampledFamily& f = fams[i];
      tablegen::BridgeFamily fam({f.r, f.theta, f.ustar}, tablegen::SolverAccuracy{1e-11});
      SliceRequest req;
      req.theta_deg = f.theta;
      req.ustar_min = req.ustar_max = f.ustar;
      req.r_min = req.r_max = f.r;
      const auto curve = TableSlice::from_data(table, req)->curve(f.r, f.ustar);
      const double dr = std::min(fam.rupture_gap(), curve->rupture_gap), dm = fam.min_gap();
      for (std::size_t k = 0; k < (contact_only ? 1 : gaps); ++k) {
        const double g = k == 0 ? dm : k == 1 ? dr * (1.0 - 1e-3 * f.u[k]) : dm + (dr - dm) * f.u[k];
        auto b = fam.stable_at_gap(g);
        if (!b) continue;
        per[i].push_back({f.theta, f.ustar, f.r, g, *b, curve->properties(g)});
      }
    }
    using Get = std::function<double(const BridgeProperties&)>;
    struct Q { const char* name; Get get; bool times_u; };
    const std::vector<Q> qs = {
        {"force", [](const BridgeProperties& p) { return p.force; }, false},
        {"delta1_deg", [](const BridgeProperties& p) { return p.delta1_deg; }, false},
        {"delta2_deg", [](const BridgeProperties& p) { return p.delta2_deg; }, false},
        {"mu_Vw", [](const BridgeProperties& p) { return p.mu_Vw.axial; }, true},
        {"mu_Ssw_ax", [](const BridgeProperties& p) { return p.mu_Ssw.axial; }, true},
        {"mu_Ssw_tr", [](const BridgeProperties& p) { return p.mu_Ssw.transverse; }, true},
        {"mu_Saw_ax", [](const BridgeProperties& p) { return p.mu_Saw.axial; }, false},
        {"mu_Saw_tr", [](const BridgeProperties& p) { return p.mu_Saw.transverse; }, false},
        {"mu_Gamma_ax", [](const BridgeProperties& p) { return p.mu_Gamma.axial; }, false},
        {"mu_Gamma_tr", [](const BridgeProperties& p) { return p.mu_Gamma.transverse; }, false}};
    nlohmann::json out;
    out["table"] = path;
    out["families"] = families;
    std::size_t npts = 0;
    double worst_id = 0, worst_id_contact = 0, worst_id_direct = 0;
    nlohmann::json worst_id_at;
    std::vector<double> worst_rel(qs.size(), 0.0), worst_share(qs.size(), 0.0), worst_share_contact(qs.size(), 0.0);
    for (const auto& v : per)
      for (const Pt& p : v) {
        ++npts;
        const BridgeProperties &d = p.direct, &l = p.lookup;
        const double ls = 1.0 / p.r + 1.0 + p.gap, scale = 2.0 * std::numbers::pi * d.force * ls;
        const bool contact = p.gap == 0.0;
        for (std::size_t q = 0; q < qs.size(); ++q) {
          const double a = qs[q].get(d), b = qs[q].get(l);
          if (a != 0.0) worst_rel[q] = std::max(worst_rel[q], std::abs(b - a) / std::abs(a));
          const double share = (q == 0 ? 2.0 * std::numbers::pi * ls : qs[q].times_u ? p.ustar : 1.0) * std::abs(b - a) / scale;
          worst_share[q] = std::max(worst_share[q], share);
          if (contact) worst_share_contact[q] = std::max(worst_share_contact[q], share);
        }
        auto residual = [&](const BridgeProperties& x) {
          const double u = p.ustar, lsx = 1.0 / p.r + 1.0 + x.gap;
          const double ax = u * (x.mu_Vw.axial + x.mu_Ssw.axial) + x.mu_Saw.axial + x.mu_Gamma.axial -
                            2.0 * std::numbers::pi * x.force * lsx;
          const double tr = u * (x.mu_Vw.transverse + x.mu_Ssw.transverse) + x.mu_Saw.transverse + x.mu_Gamma.transverse;
          return std::hypot(ax, std::sqrt(2.0) * tr) / (2.0 * std::numbers::pi * x.force * lsx);
        };
        const double rl = residual(l);
        if (rl > worst_id) {
          worst_id = rl;
          worst_id_at = {{"theta", p.theta}, {"ustar", p.ustar}, {"r", p.r}, {"gap", p.gap}};
        }
        if (contact) worst_id_contact = std::max(worst_id_contact, rl);
        worst_id_direct = std::max(worst_id_direct, residual(d));
      }
    out["points"] = npts;
    for (std::size_t q = 0; q < qs.size(); ++q) {
      out["quantities"][qs[q].name] = {{"worst_rel", worst_rel[q]}};
      if (q == 1 || q == 2) continue;  // filling angles enter the identity only through the tensors
      out["quantities"][qs[q].name]["worst_identity_share"] = worst_share[q];
      out["quantities"][qs[q].name]["worst_identity_share_contact"] = worst_share_contact[q];
    }
    out["identity_lookup_worst"] = worst_id;
    out["identity_lookup_worst_at"] = worst_id_at;
    out["identity_lookup_worst_contact"] = worst_id_contact;
    out["identity_direct_worst"] = worst_id_direct;
    std::printf("%s\n", out.dump(2).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tensor_accuracy: %s\n", e.what());
    return 1;
  }
  return 0;
}
