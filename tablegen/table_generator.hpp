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
// second derivative from central differences of the exact first one at h and h/2 (Richardson,
// error O(h^4)), h = kFoldStep min(delta1_rupt, delta1_max - delta1_rupt).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/table_data.hpp"
#include "tablegen/bridge_solver.hpp"
#include "tablegen/table_spec.hpp"

namespace munsat::tablegen {

struct GenerateOptions {
  int threads = 0;          // 0: OpenMP default
  bool progress = true;     // progress bar on stderr (throttled)
  bool certify = true;      // measure the interpolation error (TableData::cert)
  double tolerance = -1.0;  // > 0: adaptive grid to this tolerance (overrides the spec's); < 0: the spec's
  std::vector<std::string> tolerance_quantities;  // names the tolerance applies to (overrides the spec's)
};

struct GenerateSummary {
  std::size_t curves = 0, bridges = 0, invalid_points = 0, curves_above_contact = 0, solves = 0;
  std::size_t check_curves = 0;  // direct curves solved for the certificate (and refinement)
  int rounds = 0;                // certification rounds (1 on a fixed grid)
  double seconds = 0.0;
  double worst_identity_residual = 0.0;
  std::vector<std::string> problems;  // one line per curve with a problem (first 50 kept)
  std::size_t problem_curves = 0;
  int threads = 1;
};

TableData generate_table(const TableSpec& spec, const GenerateOptions& opt, GenerateSummary& summary);

// One curve's direct solution at the increasing parameters s_nodes in [0, 1] (s = 0: the fold,
// s = 1: d_min; gap(s) as in table_schema.hpp) and at the near-fold gaps d_rupt (1 - rho) for rho
// in fold_band. values[k * kNumQuantities + q] for point k: the s nodes first, then the band.
struct CurveSolution {
  double rupture_gap = 0.0, min_gap = 0.0;
  int status = int(table_schema::CurveStatus::kFailed);
  std::string problem;  // empty when every point was solved
  std::size_t n_s = 0;
  std::vector<double> values;
  std::vector<std::uint8_t> valid;
  std::vector<double> band_gap;  // the near-fold gaps
  double value(std::size_t k, int q) const { return values[k * table_schema::kNumQuantities + std::size_t(q)]; }
};
CurveSolution solve_curve(const BridgeParameters& par, double rel_tol, std::span<const double> s_nodes,
                          std::span<const double> fold_band, std::size_t* solves = nullptr);
// Copies the points 0, stride, 2 stride, ... of `c` into curve (iu, it, ir) of `t`.
void store_curve(TableData& t, std::size_t iu, std::size_t it, std::size_t ir, const CurveSolution& c,
                 std::size_t stride);

// Computes one curve (iu, it, ir) of `t` (axes set, arrays allocated) in place; returns an
// empty string when fine, otherwise a description of the problem. Exposed for tests.
std::string generate_curve(TableData& t, std::size_t iu, std::size_t it, std::size_t ir, double rel_tol,
                           std::size_t* solves = nullptr);

}  // namespace munsat::tablegen
