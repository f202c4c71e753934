#pragma once
// The interpolation error a table leaves, measured by munsat-tablegen against direct solves
// (tablegen/table_certify.hpp) and stored with it (group /certificate, tables/README.md).
//
// Per axis (theta, u*, r, gap) the lookup ("cubic" scheme) is compared with the direct solve at
// check points off the nodes of that axis and on the nodes of the others: cell midpoints and the
// position in each cell where the scheme's error factor is largest (|prod (x - x_k)| over the
// 6-point Lagrange stencil of theta, log u*, log r; the midpoint in s for cubic Hermite), at
// every gap node of the check curve and at the near-fold points d = d_rupt (1 - rho),
// rho in kFoldBand. Errors are relative (|lookup - direct| / |direct|) for F*, V*, d_rupt,
// mu_Ssw and mu_Saw; for mu_Gamma, whose components vanish inside the domain, they are
// |lookup - direct| / (2 pi F* (1/r + 1 + d*)), the share of the Eq. 4 = Eq. 5 identity.
//
// cells[axis] holds the worst error of every cell of that axis at every node of the others,
// quantity last: theta [n_u, n_t - 1, n_r, nq], u* [n_u - 1, n_t, n_r, nq], r [n_u, n_t, n_r - 1, nq],
// gap [n_u, n_t, n_r, nq] (the worst over the curve's s cells).
//
// The errors of a tensor-product interpolation add to leading order, and each axis' error at a
// point is, to the same order, that of its cell at the neighbouring nodes of the other axes. So
// the certified error of a grid box (one cell of theta, u* and r: the point's own) is the sum
// over the axes of that axis' worst error at the box's corner nodes of the others (the gap axis:
// the worst of its corner curves), and that of a table or of the part a slice reads is the worst
// of its boxes (bound_in()). The sum over the axes of their worst anywhere (axis_sum()) bounds
// it from above; it adds the end cell of one axis to the end cell of another, which no point
// has.
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace munsat {

namespace certificate {
inline constexpr std::size_t kNumAxes = 4;
enum Axis : int { kTheta = 0, kUstar, kRatio, kGapAxis };
inline constexpr std::array<std::string_view, kNumAxes> kAxisNames = {"theta", "ustar", "r", "gap"};
inline constexpr std::size_t kNumQuantities = 9;
enum Quantity : int { kForce = 0, kVolume, kRupture, kSswAx, kSswTr, kSawAx, kSawTr, kGammaAx, kGammaTr };
inline constexpr std::array<std::string_view, kNumQuantities> kQuantityNames = {
    "force", "volume", "rupture_gap", "mu_Ssw_ax", "mu_Ssw_tr", "mu_Saw_ax", "mu_Saw_tr", "mu_Gamma_ax", "mu_Gamma_tr"};
// Relative distances from the direct rupture gap of the near-fold check points.
inline constexpr std::array<double, 3> kFoldBand = {1e-3, 1e-4, 1e-5};
// Index of a quantity name (-1 if unknown).
int quantity_index(std::string_view name);
}  // namespace certificate

struct TableCertificate {
  using PerQuantity = std::array<double, certificate::kNumQuantities>;
  bool present = false;
  std::string scheme = "cubic";   // the interpolation scheme measured
  std::array<PerQuantity, certificate::kNumAxes> worst{}, rms{};
  std::array<double, certificate::kNumAxes> points{};  // compared points per axis
  std::array<std::vector<double>, certificate::kNumAxes> cells;  // see the header comment
  double tolerance = 0.0;          // adaptive target (0: fixed grid)
  std::vector<std::string> tolerance_quantities;  // the quantities the tolerance applies to
  bool converged = true;           // every certified error of those quantities <= tolerance

  std::array<std::size_t, 3> grid_shape{};  // n_u, n_t, n_r of the table certified (for bound())
  // The certified error: bound_in() over the whole grid.
  PerQuantity bound() const;
  // Sum over the axes of their worst errors (an upper bound of bound(), as the certificate was
  // first defined; printed beside it).
  PerQuantity axis_sum() const;
  // The certified error of the node box [iu0, iu0+nu) x [it0, it0+nt) x [ir0, ir0+nr) of a table
  // with n_u x n_t x n_r curves: the worst over the box's grid boxes (one cell per axis) of the
  // sum over the axes of that axis' error in the box (see the header comment).
  PerQuantity bound_in(std::size_t n_u, std::size_t n_t, std::size_t n_r, std::size_t iu0, std::size_t nu,
                       std::size_t it0, std::size_t nt, std::size_t ir0, std::size_t nr) const;
  // Expected number of cells of each axis for a grid (for shape checks).
  static std::array<std::size_t, certificate::kNumAxes> cell_shape_size(std::size_t n_u, std::size_t n_t,
                                                                        std::size_t n_r);
};

// "F* 3.1e-06, V* 4.0e-06, d_rupt 2.0e-08, tensors 9.1e-06" (the largest tensor component).
std::string certificate_text(const TableCertificate::PerQuantity& e);

}  // namespace munsat
