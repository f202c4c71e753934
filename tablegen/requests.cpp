#include "tablegen/requests.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "common/input_error.hpp"
#include "common/table_reader.hpp"
#include "tablegen/table_writer.hpp"

namespace munsat::tablegen {

BridgeParameters validated_parameters(double r, double theta_deg, double ustar, double rel_tol) {
  BridgeParameters p{r, theta_deg, ustar};
  validate(p);
  if (!(std::isfinite(rel_tol) && rel_tol >= 1e-14 && rel_tol <= 1e-2))
    throw InputError("rel-tol", fmt::format("{}", rel_tol), "allowed 1e-14 <= rel-tol <= 1e-2");
  return p;
}

void check_gap_or_delta1(bool has_gap, bool has_delta1) {
  if (has_gap == has_delta1)
    throw InputError("gap/delta1", has_gap ? "both given" : "neither given",
                     "give exactly one of --gap D (stable branch) or --delta1 DEG");
}

void validate_gap(double gap) {
  if (!(std::isfinite(gap) && gap >= -kContactRoundOff))
    throw InputError("gap", fmt::format("{}", gap),
                     fmt::format("allowed gap >= 0 (D/R2; gaps down to -{} are round-off of contact; overlapping "
                                 "spheres are not handled)", kContactRoundOff));
}

void validate_delta1(double delta1_deg) {
  if (!(std::isfinite(delta1_deg) && delta1_deg > 0.0))
    throw InputError("delta1", fmt::format("{}", delta1_deg), "allowed delta1 > 0 (degrees)");
}

BridgeProperties stable_bridge(const BridgeFamily& family, double gap) {
  validate_gap(gap);
  const auto bridge = family.stable_at_gap(gap);
  if (!bridge) {
    const BridgeParameters& p = family.solver().parameters();
    throw InputError("gap", fmt::format("{}", gap),
                     fmt::format("allowed {} <= gap <= {} (smallest gap of the stable branch{}, rupture "
                                 "distance) for r = {}, theta = {} deg, ustar = {}",
                                 family.min_gap(), family.rupture_gap(),
                                 family.reaches_contact() ? ": contact" : ", which ends above contact", p.r,
                                 p.theta_deg, p.ustar));
  }
  return *bridge;
}

BridgeProperties bridge_at_delta1(const BridgeFamily& family, double delta1_deg) {
  validate_delta1(delta1_deg);
  // InputError "delta1" beyond the admissible filling angles
  BridgeProperties bridge = family.solver().solve_delta1(delta1_deg * (std::numbers::pi / 180.0));
  bridge.rupture_gap = family.rupture_gap();
  return bridge;
}

void check_finite(const BridgeProperties& b) {
  for_each_field(b, [](const char* key, const auto& value) {
    bool finite = true;
    if constexpr (std::is_same_v<std::decay_t<decltype(value)>, AxialTensor>)
      finite = std::isfinite(value.axial) && std::isfinite(value.transverse);
    else
      finite = std::isfinite(value);
    if (!finite) throw std::runtime_error(std::string("the solver produced a non-finite ") + key + "; nothing reported");
  });
}

GeneratedTable generate_table_file(const std::string& spec_path, const std::string& out_path,
                                   const GenerateOptions& opt) {
  GeneratedTable g{load_table_spec(spec_path), {}, {}};
  if (opt.threads < 0) throw InputError("--threads", std::to_string(opt.threads), ">= 0 (0: all cores)");
  if (opt.tolerance != -1.0) check_tolerance(opt.tolerance, "--tolerance");
  if (!opt.certify && (opt.tolerance > 0 || g.spec.tolerance > 0))
    throw InputError("--no-certificate", "set", "an adaptive grid (--tolerance or adapt.tolerance) needs the certificate");
  if (!opt.tolerance_quantities.empty() && !(opt.tolerance > 0 || g.spec.tolerance > 0))
    throw InputError("--tolerance-on", "set", "an adaptive grid: give --tolerance or adapt.tolerance with it");
  check_output_writable(out_path);
  const TableData t = generate_table(g.spec, opt, g.summary);
  write_table(t, out_path);
  g.certificate = t.cert;
  g.n_u = t.n_u(), g.n_t = t.n_t(), g.n_r = t.n_r(), g.n_gap = t.n_gap();
  return g;
}

std::shared_ptr<const PairCurve> query_curve(const TableFile& file, double r, double theta_deg, double ustar,
                                             interp::Method method) {
  SliceRequest req;
  req.theta_deg = theta_deg;
  req.ustar_min = req.ustar_max = ustar;
  req.r_min = req.r_max = r;
  req.method = method;
  return TableSlice::load(file, req)->curve(r, ustar);
}

}  // namespace munsat::tablegen
