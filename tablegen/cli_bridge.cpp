// `munsat-tablegen solve` and `munsat-tablegen rupture`: one bridge as one JSON object
// (the keys of common/bridge_properties.hpp, dimensionless as in docs/bridge-math.md).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "common/bridge_properties.hpp"
#include "common/input_error.hpp"
#include "tablegen/bridge_family.hpp"
#include "tablegen/bridge_solver.hpp"
#include "tablegen/cli.hpp"

namespace munsat::tablegen::cli {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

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

void check_finite_output(const BridgeProperties& b) {
  const nlohmann::json j = b;
  for (const auto& [key, value] : j.items()) {
    auto bad = [](const nlohmann::json& v) { return !v.is_number() || !std::isfinite(v.get<double>()); };
    const bool invalid = value.is_array() ? (bad(value.at(0)) || bad(value.at(1))) : bad(value);
    if (invalid) throw std::runtime_error("the solver produced a non-finite " + key + "; nothing printed");
  }
}

void print_bridge(const BridgeProperties& b) {
  check_finite_output(b);
  // nlohmann::json prints the shortest decimal form that round-trips the double (full precision).
  std::printf("%s\n", nlohmann::json(b).dump(2).c_str());
}

BridgeParameters validated_parameters(const BridgeOptions& o) {
  BridgeParameters p{o.r, o.theta_deg, o.ustar};
  validate(p);
  if (!(std::isfinite(o.rel_tol) && o.rel_tol >= 1e-14 && o.rel_tol <= 1e-2))
    throw InputError("rel-tol", fmt::format("{}", o.rel_tol), "allowed 1e-14 <= rel-tol <= 1e-2");
  return p;
}

void run_solve(const BridgeOptions& o) {
  const bool has_gap = o.gap_option->count() > 0, has_delta1 = o.delta1_option->count() > 0;
  if (has_gap == has_delta1) {
    throw InputError("gap/delta1", has_gap ? "both given" : "neither given",
                     "give exactly one of --gap D (stable branch) or --delta1 DEG");
  }
  const BridgeParameters p = validated_parameters(o);
  if (has_gap && !(std::isfinite(o.gap) && o.gap >= -kContactRoundOff))
    throw InputError("gap", fmt::format("{}", o.gap),
                     fmt::format("allowed gap >= 0 (D/R2; gaps down to -{} are round-off of contact; overlapping "
                                 "spheres are not handled)", kContactRoundOff));
  if (has_delta1 && !(std::isfinite(o.delta1_deg) && o.delta1_deg > 0.0))
    throw InputError("delta1", fmt::format("{}", o.delta1_deg), "allowed delta1 > 0 (degrees)");

  const BridgeFamily family(p, SolverAccuracy{o.rel_tol});
  if (has_gap) {
    const auto bridge = family.stable_at_gap(o.gap);
    if (!bridge) {
      throw InputError("gap", fmt::format("{}", o.gap),
                       fmt::format("allowed {} <= gap <= {} (smallest gap of the stable branch{}, rupture "
                                   "distance) for r = {}, theta = {} deg, ustar = {}",
                                   family.min_gap(), family.rupture_gap(),
                                   family.reaches_contact() ? ": contact" : ", which ends above contact", p.r,
                                   p.theta_deg, p.ustar));
    }
    print_bridge(*bridge);
    return;
  }
  BridgeProperties bridge = family.solver().solve_delta1(o.delta1_deg * kDegree);  // InputError names delta1
  bridge.rupture_gap = family.rupture_gap();
  print_bridge(bridge);
}

void run_rupture(const BridgeOptions& o) {
  const BridgeFamily family(validated_parameters(o), SolverAccuracy{o.rel_tol});
  print_bridge(family.rupture_bridge());
}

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
