#pragma once
// Generation of a capillary table from its spec (tables/README.md): one BridgeFamily per
// (u*, theta, r) curve, OpenMP over curves with a dynamic schedule; each curve is computed
// independently into its own slot, so the result does not depend on the thread count.
//
// Per curve: d_rupt and the fold bridge from BridgeFamily; then the stable bridge at each gap
// node gap_j = d_rupt - (d_rupt - d_min) s_j^2 (table_schema.hpp) by safeguarded Newton on
// delta1 (exact d gap/d delta1 from the solver), started from an extrapolation of delta1(s)
// from the previous nodes and bracketed between the previous node's delta1 and max_delta1.
// Derivatives along s (exact, from the solver's d/d delta1 and the chain rule):
//   dX/ds = dX/d delta1 * d delta1/ds,   d delta1/ds = -2 (d_rupt - d_min) s / (d gap/d delta1),
// and at the fold (s = 0), d delta1/ds = sqrt(2 (d_rupt - d_min) / (-d2gap/d delta1^2)), the
// second derivative by a central difference of the exact first one (h = 1e-4 rad).
#include <cstddef>
#include <string>
#include <vector>

#include "common/table_data.hpp"
#include "tablegen/table_spec.hpp"

namespace munsat::tablegen {

struct GenerateOptions {
  int threads = 0;        // 0: OpenMP default
  bool progress = true;   // progress bar on stderr (throttled)
};

struct GenerateSummary {
  std::size_t curves = 0, bridges = 0, invalid_points = 0, curves_above_contact = 0, solves = 0;
  double seconds = 0.0;
  double worst_identity_residual = 0.0;
  std::vector<std::string> problems;  // one line per curve with a problem (first 50 kept)
  std::size_t problem_curves = 0;
  int threads = 1;
};

TableData generate_table(const TableSpec& spec, const GenerateOptions& opt, GenerateSummary& summary);

// Computes one curve (iu, it, ir) of `t` (axes set, arrays allocated) in place; returns an
// empty string when fine, otherwise a description of the problem. Exposed for tests.
std::string generate_curve(TableData& t, std::size_t iu, std::size_t it, std::size_t ir, double rel_tol,
                           std::size_t* solves = nullptr);

}  // namespace munsat::tablegen
