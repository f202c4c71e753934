// `munsat-tablegen solve` and `munsat-tablegen rupture`: one bridge as one JSON object
// (the keys of common/bridge_properties.hpp, dimensionless as in docs/bridge-math.md).
#include <cstdio>
#include <memory>

#include "common/bridge_properties.hpp"
#include "tablegen/bridge_family.hpp"
#include "tablegen/bridge_solver.hpp"
#include "tablegen/cli.hpp"
#include "tablegen/requests.hpp"

namespace munsat::tablegen::cli {
namespace {

struct BridgeOptions {
  double r = 1.0, theta_deg = 0.0, ustar = 0.0, rel_tol = SolverAccuracy{}.rel_tol;
  double gap = 0.0, delta1_deg = 0.0;
  CLI::Option* gap_option = nullptr;
  CLI::Option* delta1_option = nullptr;
};

void add_family_options(CLI::App& cmd, BridgeOptions& o) {
  cmd.add_option("--r", o.r, "radius ratio R2/R1 >= 1 (larger over smaller)")->required();
  cmd.add_option("--theta", o.theta_deg, "contact angle in degrees, [0, 90)")->required();
  cmd.add_option("--ustar", o.ustar, "dimensionless suction u* = u_c R2/gamma >= 0")->required();
  cmd.add_option("--rel-tol", o.rel_tol, "CVODES relative tolerance (the single accuracy knob)")
      ->capture_default_str();
}

void print_bridge(const BridgeProperties& b) {
  check_finite(b);
  // nlohmann::json prints the shortest decimal form that round-trips the double (full precision).
  std::printf("%s\n", nlohmann::json(b).dump(2).c_str());
}

BridgeFamily family_of(const BridgeOptions& o) {
  return BridgeFamily(validated_parameters(o.r, o.theta_deg, o.ustar, o.rel_tol), SolverAccuracy{o.rel_tol});
}

void run_solve(const BridgeOptions& o) {
  const bool has_gap = o.gap_option->count() > 0, has_delta1 = o.delta1_option->count() > 0;
  check_gap_or_delta1(has_gap, has_delta1);
  validated_parameters(o.r, o.theta_deg, o.ustar, o.rel_tol);
  if (has_gap) validate_gap(o.gap);
  if (has_delta1) validate_delta1(o.delta1_deg);
  const BridgeFamily family = family_of(o);
  print_bridge(has_gap ? stable_bridge(family, o.gap) : bridge_at_delta1(family, o.delta1_deg));
}

void run_rupture(const BridgeOptions& o) { print_bridge(rupture_bridge(family_of(o))); }

}  // namespace

void add_bridge_commands(CLI::App& app) {
  auto solve_options = std::make_shared<BridgeOptions>();
  CLI::App* solve = app.add_subcommand(
      "solve", "one bridge as JSON: at a filling angle (--delta1), or the stable bridge at a gap (--gap)");
  add_family_options(*solve, *solve_options);
  solve_options->gap_option = solve->add_option("--gap", solve_options->gap, "gap D/R2 >= 0 (stable branch)");
  solve_options->delta1_option =
      solve->add_option("--delta1", solve_options->delta1_deg, "filling angle on the smaller sphere (degrees)");
  solve->callback([solve_options] { run_solve(*solve_options); });

  auto rupture_options = std::make_shared<BridgeOptions>();
  CLI::App* rupture = app.add_subcommand("rupture", "the bridge at the rupture distance (the fold), as JSON");
  add_family_options(*rupture, *rupture_options);
  rupture->callback([rupture_options] { run_rupture(*rupture_options); });
}

}  // namespace munsat::tablegen::cli
