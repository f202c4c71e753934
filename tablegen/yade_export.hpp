#pragma once
// Capillary files in YADE's text format, solved directly with BridgeFamily (no table lookup), so
// that YADE's Law2_ScGeom_CapillaryPhys_Capillarity can run on munsat's bridges
// (`munsat-tablegen export-yade`).
//
// What YADE 2023.02a's reader expects (Law2_ScGeom_CapillaryPhys_Capillarity::postLoad and the
// Tableau / TableauD classes, checked against its source):
//  - Ten files in the working directory, named exactly M(r=1), M(r=1.1), M(r=1.25), M(r=1.5),
//    M(r=1.75), M(r=2), M(r=3), M(r=4), M(r=5), M(r=10) (plus the engine's suffCapFiles string),
//    loaded in that order; r is interpolated linearly between them, r > 10 gives no bridge. A
//    missing file leaves that radius ratio uninitialised (YADE only prints a warning): write all ten.
//  - Per file, whitespace-separated: r; the number of distance blocks n_D; then n_D blocks. A block
//    starts with its row count n followed by anything up to the end of that line (YADE skips it;
//    its own generator writes "n 0 0 0 0 0 0 0"), then n rows of 8 numbers
//    [d*, u*, V*, F*, delta1 (deg), delta2 (deg), nn11*, nn33*] (d* = D/R2, u* = u_c R2/gamma,
//    V* = V/R2^3, F* = F/(2 pi gamma R2), nn* / R2^2; delta1 on the smaller sphere; nn11 = nn_tr,
//    nn33 = nn_ax). The block's distance is read from its last row.
//  - Interpolation: the first block with D > d* and the one before it (linear in d*), and in each
//    block the first row with u* > P and the one before it (linear in u*); exact matches are taken
//    as they are. Hence: blocks by increasing d* and the first block at d* = 0 exactly (YADE clamps
//    overlaps to d* = 0 and would index block -1 otherwise); rows by increasing u*; a d* beyond the
//    last block or a u* beyond a block's last row gives V = F = 0, i.e. "no bridge" (the bridge is
//    erased at a distance; at contact YADE logs "No meniscus found at a contact"). So missing
//    bridges (beyond rupture at large u*) are simply absent rows: each block holds the stable
//    bridges of the u* grid's prefix that exists at that d*. A block with no row makes YADE crash
//    (it says so): never written. u* below the first row is extrapolated from the first two rows,
//    so the grid starts at u* = 0 as YADE's own files do.
//
// The grid (writesCapFile.m's layout): d* linear from 0 to d_max = the largest rupture distance over
// the u* grid (the u* = 0 one, since d_rupt falls with u*), n_gap blocks; u* = 0 then n_ustar values
// geometric from ustar_min to ustar_max. Only stable bridges (BridgeFamily::stable_at_gap; the
// fold itself at d* = d_rupt).
//
// Threads: OpenMP over the (r, u*) curves, one BridgeFamily per curve, each curve's rows computed
// by one thread only: the files are byte-identical for any thread count. Files are written
// atomically (a temporary file in the output directory renamed over the final name).
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace munsat::tablegen {

// The radius ratios YADE's capillary law loads, in its order.
inline const std::vector<double> kYadeRadiusRatios{1.0, 1.1, 1.25, 1.5, 1.75, 2.0, 3.0, 4.0, 5.0, 10.0};

struct YadeExportSpec {
  double theta_deg = 0.0;
  std::vector<double> r_values = kYadeRadiusRatios;
  double ustar_min = 0.002;  // first positive u* (writesCapFile.m's value)
  double ustar_max = 5000.0;
  int n_ustar = 349;  // geometric values from ustar_min to ustar_max (plus u* = 0: 350 rows at contact)
  int n_gap = 80;     // distance blocks from 0 to d_max
  double rel_tol = 1e-11;
  int threads = 0;  // 0: OpenMP's default
};

// Throws munsat::InputError naming the option (theta, r, ustar-min, ustar-max, n-ustar, n-gap,
// rel-tol, threads) for values outside their ranges.
void validate(const YadeExportSpec& spec);

// u* of every row position: 0, then n_ustar values geometric from ustar_min to ustar_max.
std::vector<double> yade_suctions(const YadeExportSpec& spec);

// "M(r=1)", "M(r=1.25)": r in its shortest round-trip decimal form (as YADE's names are written).
std::string yade_file_name(double r);

struct YadeRow {
  double gap = 0, ustar = 0, volume = 0, force = 0, delta1_deg = 0, delta2_deg = 0, nn11 = 0, nn33 = 0;
};

struct YadeFile {
  double r = 1.0;
  std::vector<std::vector<YadeRow>> blocks;  // by increasing d*, rows by increasing u*
  double max_rupture_gap = 0.0;              // d_max
  long rows = 0;
  // Bridges that exist at a (d*, u*) after a u* at which none exists at that d* (the reader cannot
  // represent them: it stops at the first missing u*); counted, not written. 0 when d_rupt falls with u*.
  long unrepresentable = 0;
  int dropped_blocks = 0;  // blocks with no bridge at all (not written; YADE crashes on them)
};

// Solve one file's bridges. progress: optional stream for progress lines (stderr in the CLI).
YadeFile compute_yade_file(double r, const YadeExportSpec& spec, std::ostream* progress = nullptr);

// The file's text in YADE's format (full double precision, tab-separated).
std::string format_yade_file(const YadeFile& file);

// Parse a file in YADE's format the way YADE reads it (for tests and tools). Throws
// munsat::FileFormatError on a structure YADE could not read.
YadeFile parse_yade_file(const std::filesystem::path& path);

struct YadeExportReport {
  std::vector<std::filesystem::path> files;
  long rows = 0;
  long unrepresentable = 0;
};

// Validate, check that out_dir is (or can be made) a writable directory (InputError "out-dir"),
// then compute and write every file atomically.
YadeExportReport export_yade(const YadeExportSpec& spec, const std::filesystem::path& out_dir,
                             std::ostream* progress = nullptr);

}  // namespace munsat::tablegen
