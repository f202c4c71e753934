// `munsat-tablegen export-yade`: YADE capillary files M(r=X) solved directly (yade_export.hpp).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string>

#include "tablegen/cli.hpp"
#include "tablegen/yade_export.hpp"

namespace munsat::tablegen::cli {
namespace {

struct YadeOptions {
  YadeExportSpec spec;
  std::string out_dir;
};

void run_export(const YadeOptions& o) {
  const YadeExportReport rep = export_yade(o.spec, o.out_dir, &std::cerr);
  std::cerr << fmt::format("export-yade: wrote {} files ({} rows) to {}\n", rep.files.size(), rep.rows, o.out_dir);
  if (rep.unrepresentable > 0)
    std::cerr << fmt::format(
        "export-yade: warning: {} bridges follow a missing u* in their block and were left out (YADE's reader "
        "stops at the first u* without a bridge)\n",
        rep.unrepresentable);
  for (const auto& f : rep.files) std::printf("%s\n", f.string().c_str());
}

}  // namespace

void add_yade_commands(CLI::App& app) {
  auto o = std::make_shared<YadeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export-yade",
      "capillary files M(r=X) in YADE's text format (Law2_ScGeom_CapillaryPhys_Capillarity), solved directly: "
      "d* linear from 0 to the largest rupture distance, u* = 0 then geometric, stable bridges only");
  cmd->add_option("--theta", o->spec.theta_deg, "contact angle in degrees, [0, 90)")->required();
  cmd->add_option("--out-dir", o->out_dir, "output directory (created if missing); YADE reads the files from its "
                                           "working directory")
      ->required();
  cmd->add_option("--r", o->spec.r_values, "radius ratios R2/R1 >= 1, comma separated (default: YADE's ten)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--ustar-min", o->spec.ustar_min, "first positive u* of the geometric sequence")->capture_default_str();
  cmd->add_option("--ustar-max", o->spec.ustar_max, "last u* of the geometric sequence")->capture_default_str();
  cmd->add_option("--n-ustar", o->spec.n_ustar, "number of geometric u* values (u* = 0 is added first)")
      ->capture_default_str();
  cmd->add_option("--n-gap", o->spec.n_gap, "number of distance blocks, d* linear from 0 to d_max")
      ->capture_default_str();
  cmd->add_option("--rel-tol", o->spec.rel_tol, "CVODES relative tolerance")->capture_default_str();
  cmd->add_option("--threads", o->spec.threads, "OpenMP threads (0: all cores)")->capture_default_str();
  cmd->callback([o] { run_export(*o); });
}

}  // namespace munsat::tablegen::cli
