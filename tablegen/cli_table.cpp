// munsat-tablegen generate | query (the table side of the CLI).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/input_error.hpp"
#include "common/interpolation.hpp"
#include "common/table_lookup.hpp"
#include "common/table_reader.hpp"
#include "tablegen/bridge_family.hpp"
#include "tablegen/cli.hpp"
#include "tablegen/requests.hpp"
#include "tablegen/table_generator.hpp"
#include "tablegen/table_spec.hpp"
#include "tablegen/table_writer.hpp"

namespace munsat::tablegen::cli {

namespace {

struct GenerateArgs {
  std::string spec, out;
  int threads = 0;
  bool quiet = false;
  double tolerance = -1.0;
  std::string tolerance_on;  // comma-separated quantity names, or "all"; empty: the spec's
  bool no_certificate = false;
};

// "--tolerance-on" as quantity names (every one of them for "all").
std::vector<std::string> tolerance_quantities(const std::string& list) {
  std::string allowed;
  for (auto q : certificate::kQuantityNames) allowed += (allowed.empty() ? "" : ", ") + std::string(q);
  std::vector<std::string> out;
  if (list == "all") {
    for (auto q : certificate::kQuantityNames) out.emplace_back(q);
    return out;
  }
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const std::size_t e = std::min(list.find(',', pos), list.size());
    const std::string name = list.substr(pos, e - pos);
    if (certificate::quantity_index(name) < 0)
      throw InputError("--tolerance-on", list, "\"all\" or comma-separated names from: " + allowed);
    out.push_back(name);
    pos = e + 1;
  }
  return out;
}

struct QueryArgs {
  std::string table, method = "cubic";
  double r = 1.0, theta = 0.0, ustar = 1.0, gap = 0.0;
};

void print_certificate(const TableCertificate& c, const GenerateSummary& sum) {
  namespace cf = certificate;
  if (!c.present) {
    std::printf("  not certified\n");
    return;
  }
  std::printf("  certificate (%zu check curves, %d round%s): interpolation error vs direct solves, worst / RMS per axis\n",
              sum.check_curves, sum.rounds, sum.rounds == 1 ? "" : "s");
  std::printf("    %-12s", "quantity");
  for (auto a : cf::kAxisNames) std::printf(" %21s", std::string(a).c_str());
  std::printf(" %9s\n", "certified");
  const auto bound = c.bound();
  for (std::size_t q = 0; q < cf::kNumQuantities; ++q) {
    std::printf("    %-12s", std::string(cf::kQuantityNames[q]).c_str());
    for (std::size_t a = 0; a < cf::kNumAxes; ++a) std::printf("   %9.2e / %9.2e", c.worst[a][q], c.rms[a][q]);
    std::printf(" %9.2e\n", bound[q]);
  }
  if (c.tolerance > 0) {
    std::string qs;
    for (const auto& n : c.tolerance_quantities) qs += (qs.empty() ? "" : ", ") + n;
    std::printf("  adaptive grid, tolerance %.3g on %s: %s\n", c.tolerance, qs.c_str(),
                c.converged ? "every certified error below it" : "NOT reached (see problems)");
  }
}

void run_generate(const GenerateArgs& a) {
  GenerateOptions opt;
  opt.threads = a.threads;
  opt.progress = !a.quiet;
  opt.tolerance = a.tolerance;
  if (!a.tolerance_on.empty()) opt.tolerance_quantities = tolerance_quantities(a.tolerance_on);
  opt.certify = !a.no_certificate;
  const GeneratedTable g = generate_table_file(a.spec, a.out, opt);
  const TableSpec& spec = g.spec;
  const GenerateSummary& sum = g.summary;
  std::printf("munsat-tablegen generate: %s -> %s\n", a.spec.c_str(), a.out.c_str());
  std::printf("  material %s, gamma %.6g N/m; grid u* %zu x theta %zu x r %zu x gap %zu (%zu curves)\n",
              spec.material.c_str(), spec.surface_tension, g.n_u, g.n_t, g.n_r, g.n_gap, sum.curves);
  std::printf("  bridges %zu (invalid points %zu), solves %zu, %.2f s on %d threads\n", sum.bridges,
              sum.invalid_points, sum.solves, sum.seconds, sum.threads);
  std::printf("  worst identity residual %.3e; curves ending above contact %zu; curves with problems %zu\n",
              sum.worst_identity_residual, sum.curves_above_contact, sum.problem_curves);
  print_certificate(g.certificate, sum);
  for (const auto& p : sum.problems) std::printf("  problem: %s\n", p.c_str());
  if (sum.problem_curves > sum.problems.size())
    std::printf("  ... and %zu more curves with problems\n", sum.problem_curves - sum.problems.size());
}

double rel(double lookup, double direct) {
  const double d = std::abs(direct);
  return d > 0 ? std::abs(lookup - direct) / d : std::abs(lookup - direct);
}

nlohmann::json rel_errors(const nlohmann::json& l, const nlohmann::json& d) {
  nlohmann::json e = nlohmann::json::object();
  for (auto it = d.begin(); it != d.end(); ++it) {
    if (!l.contains(it.key())) continue;
    const auto& lv = l[it.key()];
    if (it->is_number() && lv.is_number())
      e[it.key()] = rel(lv.get<double>(), it->get<double>());
    else if (it->is_array() && lv.is_array() && it->size() == lv.size()) {
      nlohmann::json arr = nlohmann::json::array();
      for (std::size_t i = 0; i < it->size(); ++i) arr.push_back(rel(lv[i].get<double>(), (*it)[i].get<double>()));
      e[it.key()] = arr;
    }
  }
  e.erase("identity_residual");  // a residual, not a quantity
  return e;
}

void run_query(const QueryArgs& a) {
  const interp::Method m = interp::parse_method(a.method);
  if (!std::isfinite(a.gap)) throw InputError("--gap", fmt::format("{}", a.gap), "a finite number (gap / R2)");
  TableFile file(a.table);
  const auto curve = query_curve(file, a.r, a.theta, a.ustar, m);
  const auto& slice = curve->slice;  // the slice the query reads (its certificate)
  nlohmann::json out;
  out["method"] = interp::method_name(m);
  out["table"] = a.table;
  if (slice->certified()) {
    nlohmann::json ce = nlohmann::json::object();
    for (std::size_t q = 0; q < certificate::kNumQuantities; ++q)
      ce[std::string(certificate::kQuantityNames[q])] = slice->certified_error()[q];
    out["certified_error"] = ce;  // of the slice this query reads
  } else {
    out["certified_error"] = nullptr;  // the table was generated without a certificate
  }
  const bool ruptured = curve->ruptured(a.gap);
  out["ruptured"] = ruptured;
  // The documented lookup conventions: overlap is evaluated at contact, below d_min at d_min.
  if (!ruptured) out["lookup"] = curve->properties(a.gap);
  else out["lookup"] = nullptr;
  const double rel_tol = file.header().meta.rel_tol > 0 ? file.header().meta.rel_tol : 1e-10;
  BridgeFamily fam(BridgeParameters{a.r, a.theta, a.ustar}, SolverAccuracy{rel_tol});
  const double g = a.gap < 0 ? 0.0 : std::max(a.gap, fam.min_gap());
  const auto direct = g < fam.rupture_gap() ? fam.stable_at_gap(g) : std::nullopt;
  if (direct) {
    out["direct"] = *direct;
  } else {
    out["direct"] = nullptr;
    out["direct_rupture_gap"] = fam.rupture_gap();
  }
  if (direct && !ruptured) out["rel_error"] = rel_errors(out["lookup"], out["direct"]);
  else out["rel_error"] = nullptr;
  // The table's rupture distance against the direct one, and whether the difference lies within
  // the slice's certified d_rupt error (a lookup "bridge" beyond the direct rupture is then one).
  const double rupture_error = std::abs(curve->rupture_gap - fam.rupture_gap()) / fam.rupture_gap();
  out["rupture_gap_rel_error"] = rupture_error;
  if (slice->certified()) {
    const bool within = rupture_error <= slice->certified_error()[certificate::kRupture];
    out["rupture_gap_within_certified"] = within;
  }
  std::printf("%s\n", out.dump(2).c_str());
}

}  // namespace

void add_table_commands(CLI::App& app) {
  auto ga = std::make_shared<GenerateArgs>();
  CLI::App* gen = app.add_subcommand("generate", "generate an HDF5 capillary table from a TOML spec (tables/README.md)");
  gen->add_option("--spec", ga->spec, "TOML spec (e.g. tables/water_glass.toml)")->required();
  gen->add_option("--out", ga->out, "output HDF5 file (written as OUT.tmp, renamed when complete)")->required();
  gen->add_option("--threads", ga->threads, "OpenMP threads (0: all cores)");
  gen->add_flag("--quiet", ga->quiet, "no progress bar");
  gen->add_option("--tolerance", ga->tolerance,
                  "adaptive grid: design the axes again each round until every certified error is below TOL "
                  "(overrides adapt.tolerance)");
  gen->add_option("--tolerance-on", ga->tolerance_on,
                  "the quantities the tolerance applies to: \"all\" or comma-separated names (overrides adapt.quantities)");
  gen->add_flag("--no-certificate", ga->no_certificate, "skip the certificate (faster; fixed grids only)");
  gen->callback([ga] { run_generate(*ga); });

  auto qa = std::make_shared<QueryArgs>();
  CLI::App* q = app.add_subcommand("query", "look a bridge up in a table and compare with the direct solve (JSON)");
  q->add_option("--table", qa->table, "HDF5 table written by generate")->required();
  q->add_option("--r", qa->r, "radius ratio R2/R1 >= 1")->required();
  q->add_option("--theta", qa->theta, "contact angle (deg)")->required();
  q->add_option("--ustar", qa->ustar, "u* = u_c R2/gamma")->required();
  q->add_option("--gap", qa->gap, "gap / R2 (< 0: overlap, evaluated at contact)")->required();
  q->add_option("--method", qa->method, "interpolation: linear | cubic")->default_val("cubic");
  q->callback([qa] { run_query(*qa); });
}

}  // namespace munsat::tablegen::cli
