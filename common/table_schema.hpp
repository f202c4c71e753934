#pragma once
// The HDF5 capillary-table schema shared by munsat-tablegen (writer) and the lookup (reader).
// Documented for users in tables/README.md; bump kSchemaVersion on any incompatible change.
//
// Grid: axes ustar[n_u] (u* = u_c R2/gamma, increasing), theta_deg[n_t], r[n_r] (R2/R1 >= 1),
// and a per-curve gap axis built from the uniform parameter s_j = j/(n_gap-1) in [0, 1]:
//     gap(s) = d_rupt - (d_rupt - d_min) s^2        (s = 0 at rupture, s = 1 at d_min)
// so points crowd towards the rupture fold, where quantities go like sqrt(d_rupt - d); every
// quantity is a smooth (analytic) function of s on [0, 1], the fold included.
// d_min is 0 (contact) unless the stable branch ends above contact (large r, small u*); then
// /curve/status says kEndsAboveContact.
// Every bridge quantity is a dataset of shape [n_u, n_t, n_r, n_gap] (C order, last index
// fastest) under /bridge/; per-curve values (shape [n_u, n_t, n_r]) live under /curve/.
// Every dataset carries a string attribute "units" (kUnits below); the reader checks it.
// No dataset contains NaN: a point that could not be solved holds 0 and valid = 0.
#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>

#include "common/table_certificate.hpp"

namespace munsat::table_schema {

inline constexpr int kSchemaVersion = 1;
inline constexpr std::string_view kFormatName = "munsat-capillary-table";

// Root attributes.
inline constexpr std::string_view kAttrFormat = "format";                  // == kFormatName
inline constexpr std::string_view kAttrSchemaVersion = "schema_version";  // int
inline constexpr std::string_view kAttrGeneratorVersion = "generator_version";
inline constexpr std::string_view kAttrScaling = "scaling";              // text, the conventions of docs/bridge-math.md
inline constexpr std::string_view kAttrMaterial = "material";            // spec's material name
inline constexpr std::string_view kAttrSurfaceTension = "surface_tension_N_per_m";
inline constexpr std::string_view kAttrRelTolerance = "solver_rel_tolerance";
inline constexpr std::string_view kAttrSpec = "spec_toml";               // the spec text, verbatim
inline constexpr std::string_view kAttrGapParametrisation = "gap_parametrisation";
inline constexpr std::string_view kAttrDerivatives = "derivatives";      // how d*_ds were obtained
inline constexpr std::string_view kAttrWorstResidual = "worst_identity_residual";  // double
inline constexpr std::string_view kAttrUnits = "units";                  // per-dataset attribute
// "crc32:xxxxxxxx" over the whole content (common/table_digest.hpp); checked on open, recorded in checkpoints.
inline constexpr std::string_view kAttrContentDigest = "content_digest";

inline constexpr std::string_view kScalingText =
    "YADE scaling: R2 = larger radius, r = R2/R1 >= 1, u* = u_c R2/gamma, lengths / R2, "
    "F* = F/(2 pi gamma R2) (attractive > 0), V* = V/R2^3, areas / R2^2, E* = E/(gamma R2^2), "
    "angles in degrees";
inline constexpr std::string_view kGapParametrisationText =
    "gap(s) = d_rupt - (d_rupt - d_min) s^2, s = /axes/s uniform in [0,1] (s=0 rupture, s=1 d_min)";

// Axes (1-D datasets).
inline constexpr std::string_view kAxisUstar = "/axes/ustar";
inline constexpr std::string_view kAxisTheta = "/axes/theta_deg";
inline constexpr std::string_view kAxisRatio = "/axes/r";
inline constexpr std::string_view kAxisS = "/axes/s";  // uniform in [0, 1]

// Per-curve datasets [n_u, n_t, n_r].
inline constexpr std::string_view kCurveRupture = "/curve/rupture_gap";  // d_rupt / R2
inline constexpr std::string_view kCurveMinGap = "/curve/min_gap";      // d_min / R2 (0: reaches contact)
inline constexpr std::string_view kCurveStatus = "/curve/status";       // int32: see CurveStatus

enum class CurveStatus : int { kOk = 0, kEndsAboveContact = 1, kFailed = 2 };

// Per-bridge datasets [n_u, n_t, n_r, n_gap], all double, all dimensionless (scaling.hpp).
// mu_Vw is V* [1, 1] (= volume), so it is not stored separately.
inline constexpr std::string_view kBridgeGroup = "/bridge";
inline constexpr std::size_t kNumQuantities = 18;
inline constexpr std::array<std::string_view, kNumQuantities> kBridgeQuantities = {
    "gap",        "volume",     "force",       "delta1_deg",  "delta2_deg",  "neck_radius",
    "area",       "energy",     "mu_Vw_ax",    "mu_Ssw_ax",   "mu_Ssw_tr",   "mu_Saw_ax",
    "mu_Saw_tr",  "mu_Gamma_ax", "mu_Gamma_tr", "dforce_ds",   "dvolume_ds", "identity_residual"};
// Index of each quantity in kBridgeQuantities (and in the in-memory TableData).
enum Quantity : int {
  kGap = 0, kVolume, kForce, kDelta1, kDelta2, kNeckRadius, kArea, kEnergy, kMuVwAx, kMuSswAx,
  kMuSswTr, kMuSawAx, kMuSawTr, kMuGammaAx, kMuGammaTr, kDForceDs, kDVolumeDs, kIdentityResidual
};
// "units" attribute of each /bridge/ dataset, in the order above.
inline constexpr std::array<std::string_view, kNumQuantities> kUnits = {
    "R2",     "R2^3",   "2 pi gamma R2", "deg",  "deg",  "R2",
    "R2^2",   "gamma R2^2", "R2^3", "R2^3", "R2^3", "R2^2",
    "R2^2",   "R2^2",   "R2^2",   "2 pi gamma R2", "R2^3", "1"};
inline constexpr std::string_view kUnitsUstar = "1";
inline constexpr std::string_view kUnitsTheta = "deg";
inline constexpr std::string_view kUnitsRatio = "1";
inline constexpr std::string_view kUnitsS = "1";
inline constexpr std::string_view kUnitsCurveGap = "R2";
inline constexpr std::string_view kUnitsStatus = "1";
inline constexpr std::string_view kUnitsValid = "1";
// dforce_ds, dvolume_ds: derivatives along the s axis above (finite at the fold), for Hermite lookup.
// "valid" (uint8, same shape): 1 where the bridge was solved; a 0 point is never used by the lookup.
inline constexpr std::string_view kBridgeValid = "/bridge/valid";

// Optional group /certificate: the interpolation error the table leaves (table_certificate.hpp).
inline constexpr std::string_view kCertificateGroup = "/certificate";
inline constexpr std::string_view kCertificateMeasureText =
    "lookup (cubic) vs direct solve at check points off the nodes of one axis, on the nodes of the others "
    "(near the fold, off the s nodes: vs the check curve's own s-interpolation, except on the gap axis): "
    "|lookup - reference| / |direct| (mu_Gamma: / (2 pi F* (1/r + 1 + d*))); the table's certified error of a "
    "quantity is the worst grid box's sum over the axes of their cell errors at its corners (bound)";
// Shapes of /certificate/cells_<axis>: theta, ustar, r, gap (quantity last).
inline std::array<std::array<std::size_t, 4>, 4> certificate_cell_dims(std::size_t n_u, std::size_t n_t, std::size_t n_r) {
  constexpr std::size_t nq = certificate::kNumQuantities;
  auto m1 = [](std::size_t n) { return n > 0 ? n - 1 : 0; };
  return {{{n_u, m1(n_t), n_r, nq}, {m1(n_u), n_t, n_r, nq}, {n_u, n_t, m1(n_r), nq}, {n_u, n_t, n_r, nq}}};
}

inline double gap_from_s(double s, double rupture_gap, double min_gap) {
  return rupture_gap - (rupture_gap - min_gap) * s * s;
}
inline double s_from_gap(double gap, double rupture_gap, double min_gap) {
  return std::sqrt((rupture_gap - gap) / (rupture_gap - min_gap));
}

}  // namespace munsat::table_schema
