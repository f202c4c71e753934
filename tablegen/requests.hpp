#pragma once
// What the munsat-tablegen subcommands compute, without the printing: the validated bridge of
// `solve` / `rupture`, the table of `generate`, the lookup of `query`. The command line
// (cli_*.cpp) and the Python module (python/) both call these, so they give the same numbers and
// the same InputError (key, value, allowed range) for the same request.
#include <memory>
#include <string>

#include "common/bridge_properties.hpp"
#include "common/interpolation.hpp"
#include "common/table_lookup.hpp"
#include "tablegen/bridge_family.hpp"
#include "tablegen/table_generator.hpp"
#include "tablegen/table_spec.hpp"

namespace munsat {
class TableFile;
}

namespace munsat::tablegen {

// r >= 1, 0 <= theta < 90 deg, u* >= 0 (keys "r", "theta", "ustar") and 1e-14 <= rel_tol <= 1e-2
// (key "rel-tol"); InputError otherwise.
BridgeParameters validated_parameters(double r, double theta_deg, double ustar, double rel_tol);

// `solve` takes exactly one of a gap and a filling angle (InputError "gap/delta1" otherwise).
void check_gap_or_delta1(bool has_gap, bool has_delta1);
// gap >= -kContactRoundOff and finite (InputError "gap"); delta1 > 0 degrees and finite (InputError "delta1").
void validate_gap(double gap);
void validate_delta1(double delta1_deg);

// The stable bridge of `family` at gap D/R2 (rupture_gap filled). InputError "gap" for a gap that
// is negative or not finite, or outside [min_gap, rupture_gap] (the message gives both ends).
BridgeProperties stable_bridge(const BridgeFamily& family, double gap);
// The bridge at filling angle delta1 (degrees, > 0; InputError "delta1" otherwise), rupture_gap filled.
BridgeProperties bridge_at_delta1(const BridgeFamily& family, double delta1_deg);
// The bridge at the rupture distance (the fold).
inline BridgeProperties rupture_bridge(const BridgeFamily& family) { return family.rupture_bridge(); }

// std::runtime_error when any field of a solved bridge is not finite (nothing is reported then).
void check_finite(const BridgeProperties& b);

// `generate`: reads the spec, checks that out_path can be written (before the long part),
// generates and writes the table (as OUT.tmp, renamed when complete). threads 0: all cores.
struct GeneratedTable {
  TableSpec spec;  // its axes are the table's start (an adaptive grid inserts nodes: n_u .. n_gap)
  GenerateSummary summary;
  TableCertificate certificate;
  std::size_t n_u = 0, n_t = 0, n_r = 0, n_gap = 0;  // the generated grid
};
GeneratedTable generate_table_file(const std::string& spec_path, const std::string& out_path,
                                   const GenerateOptions& opt);

// `query`: the pair curve at one (r, theta, u*) of a table, built from the slice that covers
// exactly that point (InputError naming the range the table lacks otherwise). Its properties(gap)
// and ruptured(gap) follow the documented gap conventions of common/table_lookup.hpp.
std::shared_ptr<const PairCurve> query_curve(const TableFile& file, double r, double theta_deg, double ustar,
                                             interp::Method method);

}  // namespace munsat::tablegen
