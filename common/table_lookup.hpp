#pragma once
// Capillary-table lookup for a DEM hot loop.
//
// Three levels, each built once from the one above:
//   TableSlice  - the table interpolated to the scene's contact angle theta and restricted to the
//                 u* and r ranges the scene can produce: arrays [n_u, n_r, n_gap]. Built from a
//                 hyperslab of the file (only the theta stencil and the needed u*, r index
//                 ranges are read). Out-of-table requests fail here (InputError saying which range
//                 to add to the spec); nothing later extrapolates.
//   PairCurve   - one (r, u*) pair class: the slice collapsed along u* and r to a 1-D curve in
//                 s = sqrt((d_rupt - d)/(d_rupt - d_min)), as cubic segments (Hermite with the
//                 table's s-derivatives, or linear), for F* and V*; plus the u*, r stencils for
//                 every other quantity (properties(), for output).
//   PairBridge  - per wet pair, built at bridge formation: a pointer to its PairCurve and the
//                 pair's scales (R2, d_rupt in metres, 2 pi gamma R2). Each step costs one sqrt
//                 and one cubic (force_star).
// Interpolation coordinates: theta in degrees, log u*, log r, and s (uniform); interpolated
// values: log d_rupt, log F*, log V* (all > 0; near-linear in log u*), and the logs of the other
// positive power-law-like quantities (filling angles, neck radius, area, mu_Ssw, mu_Saw;
// TableSlice::in_log), the rest (energy, mu_Gamma) as they are.
// "cubic": Lagrange through 6 nodes per axis (interp::kCrossPoints; quintic) in theta, log u*,
// log r -- done once per slice / pair class, never per step -- and cubic Hermite in s with the
// table's exact d/ds of F* and V* (6-point Lagrange in s for the other quantities, output only).
// "linear": multilinear in the same coordinates and values.
// Why log d_rupt matters: near the fold F* - F*_rupt ~ sqrt(d_rupt - d), so an error eps in the
// interpolated d_rupt costs ~sqrt(eps) in F* right at rupture; log d_rupt is near-linear in
// log u* and its interpolation error is ~20x smaller than that of d_rupt itself.
//
// Gap conventions (documented results, never extrapolation):
//   gap >= d_rupt           : no bridge (ruptured() is true; force_star returns the value at rupture)
//   0 <= gap < d_rupt       : the stable bridge at that gap
//   gap < 0 (overlap)       : evaluated at contact (gap = 0), as YADE does
//   gap < d_min (curve ends above contact, large r and small u*): evaluated at d_min, the
//                             smallest gap with a stable bridge (the table's last node)
#include <cmath>
#include <cstddef>
#include <map>
#include <memory>
#include <memory_resource>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "common/bridge_properties.hpp"
#include "common/interpolation.hpp"
#include "common/table_data.hpp"

namespace munsat {

class TableFile;
class TableSlice;

struct SliceRequest {
  double theta_deg = 0.0;
  double ustar_min = 1.0, ustar_max = 1.0;  // u* range the scene produces
  double r_min = 1.0, r_max = 1.0;          // r range the scene produces
  interp::Method method = interp::Method::kCubic;
};

// The 1-D curve in s of one (r, u*) pair class.
struct PairCurve {
  double r = 1.0, ustar = 0.0, theta_deg = 0.0;
  double rupture_gap = 0.0;  // d_rupt / R2 (interpolated)
  double min_gap = 0.0;      // d_min / R2 (interpolated)
  double inv_range = 0.0;    // 1 / (d_rupt - d_min)
  double x_max = 1.0;        // largest s^2 used: 1, or the s^2 of contact when d_min < 0
  double n_seg = 1.0;        // number of s segments (n_gap - 1), as a double
  int last_seg = 0;          // n_seg - 1
  // One per s segment, F* and V* side by side: a segment is 64 bytes, one cache line, so a
  // force-and-volume evaluation touches one line of the curve.
  struct Segment {
    interp::Cubic force, volume;
  };
  std::vector<Segment> segments;
  interp::Stencil stencil_u, stencil_r;      // into the slice, for properties()
  std::shared_ptr<const TableSlice> slice;   // keeps the slice alive for properties()

  // Segment index and local coordinate for a dimensionless gap.
  void locate(double gap_star, int& seg, double& t) const {
    locate_segment(gap_star, rupture_gap, inv_range, x_max, n_seg, last_seg, seg, t);
  }
  static void locate_segment(double gap_star, double rupture_gap, double inv_range, double x_max, double n_seg,
                             int last_seg, int& seg, double& t) {
    double x = (rupture_gap - gap_star) * inv_range;
    x = x < 0.0 ? 0.0 : (x > x_max ? x_max : x);
    const double u = std::sqrt(x) * n_seg;
    seg = static_cast<int>(u);
    seg = seg > last_seg ? last_seg : seg;
    t = u - seg;
  }
  // The bridge force (N) at a dimensionless gap: force_scale = 2 pi gamma R2 times F* of the
  // segment the gap falls in (returned in seg_used). The one force formula of a bridge
  // (PairBridge and the wet kernel's hot copy use it).
  static double force_newton_at(const Segment* seg, double gap_star, double rupture_gap, double inv_range,
                                double x_max, double n_seg, int last_seg, double force_scale, int& seg_used) {
    double t;
    locate_segment(gap_star, rupture_gap, inv_range, x_max, n_seg, last_seg, seg_used, t);
    return force_scale * seg[seg_used].force(t);
  }
  bool ruptured(double gap_star) const { return gap_star >= rupture_gap; }
  double force_star(double gap_star) const {
    int i;
    double t;
    locate(gap_star, i, t);
    return segments[static_cast<std::size_t>(i)].force(t);
  }
  void force_volume_star(double gap_star, double& f, double& v) const {
    int i;
    double t;
    locate(gap_star, i, t);
    const Segment& sg = segments[static_cast<std::size_t>(i)];
    f = sg.force(t);
    v = sg.volume(t);
  }
  double volume_star(double gap_star) const {
    int i;
    double t;
    locate(gap_star, i, t);
    return segments[static_cast<std::size_t>(i)].volume(t);
  }
  // Every quantity of the table at this gap (dimensionless; gap conventions above). For a gap
  // beyond rupture it returns the bridge at rupture: check ruptured() first. The quantities other
  // than F*, V* are collapsed along u*, r at the s nodes of their stencil on each call (no state
  // kept); PreparedPairCurve does that once for curves looked up many times.
  BridgeProperties properties(double gap_star) const;
};

// A pair curve prepared for many full-record lookups (munsat.Table.query): every quantity of
// properties() other than F*, V* collapsed along u* and r at each s node once (12 values per s
// node, side by side), so a record is one s-stencil over 6 consecutive node rows (9-10 cache
// lines) instead of one s x u* x r stencil. properties() is bitwise PairCurve::properties() (the
// same locate, s-stencil and assembly code on the same values).
// The F*, V* segments (a copy) and the node rows sit in one 64-byte aligned block (~4 KB at the
// default n_gap) from the given memory resource, so that a caller holding many curves can keep
// them in few pages; the object's first 64 bytes hold what locating a gap needs, so a batched
// caller can prefetch it (prefetch()), locate, prefetch the record's lines (prefetch(Location))
// and evaluate later.
class alignas(64) PreparedPairCurve {
 public:
  explicit PreparedPairCurve(std::shared_ptr<const PairCurve> curve,
                             std::pmr::memory_resource* memory = std::pmr::get_default_resource());
  ~PreparedPairCurve();
  PreparedPairCurve(PreparedPairCurve&& o) noexcept;  // takes o's block
  PreparedPairCurve(const PreparedPairCurve&) = delete;
  PreparedPairCurve& operator=(const PreparedPairCurve&) = delete;
  PreparedPairCurve& operator=(PreparedPairCurve&&) = delete;

  const PairCurve& curve() const { return *curve_; }
  bool ruptured(double gap_star) const { return gap_star >= rupture_gap_; }
  BridgeProperties properties(double gap_star) const { return properties(locate(gap_star)); }
  // F* and V* at a gap (bitwise PairCurve::force_volume_star and properties()' force, volume).
  void force_volume_star(double gap_star, double& f, double& v) const {
    const Location at = locate(gap_star);
    const PairCurve::Segment& sg = segments_[at.seg];
    f = sg.force(at.t);
    v = sg.volume(at.t);
  }

  // The steps of properties(), for batched lookups.
  struct Location {
    int seg;   // s segment
    double t;  // local coordinate in it
  };
  Location locate(double gap_star) const {
    Location at;
    PairCurve::locate_segment(gap_star, rupture_gap_, inv_range_, x_max_, n_seg_, last_seg_, at.seg, at.t);
    return at;
  }
  BridgeProperties properties(const Location& at) const;
  void prefetch() const { __builtin_prefetch(this); }
  // The lines a record at `at` reads: its F*, V* segment (one line) and the s-stencil's node rows.
  void prefetch(const Location& at) const {
    __builtin_prefetch(segments_ + at.seg);
    const char* a = reinterpret_cast<const char*>(nodes_ + stencil_first(at.seg) * kRow);
    const char* b = a + stencil_bytes_ - 1;
    for (; a <= b; a += 64) __builtin_prefetch(a);
    __builtin_prefetch(b);
  }
  static constexpr std::size_t kRow = 12;  // values per s node (the quantities of properties() but F*, V*)

 private:
  std::size_t stencil_first(int seg) const {
    return method_ == interp::Method::kLinear
               ? std::size_t(seg)
               : interp::interval_nodes(std::size_t(seg), std::size_t(n_gap_), method_).first;
  }
  // locate(), ruptured(), prefetch(): the first cache line
  const PairCurve::Segment* segments_;  // [s segment], in block_
  const double* nodes_;                 // [s node][kRow], in block_
  double rupture_gap_, inv_range_, x_max_, n_seg_;
  int last_seg_;
  int n_gap_;
  int stencil_bytes_;  // of the s-stencil's rows (2 linear, min(6, n_gap) cubic)
  interp::Method method_;
  // properties()
  double min_gap_, r_, theta_deg_, ustar_;
  std::shared_ptr<const PairCurve> curve_;
  std::pmr::memory_resource* memory_;
  void* block_;
  std::size_t block_bytes_;
};

class TableSlice : public std::enable_shared_from_this<TableSlice> {
 public:
  // Reads the needed hyperslab of the file and interpolates to theta.
  static std::shared_ptr<const TableSlice> load(const TableFile& file, const SliceRequest& req);
  static std::shared_ptr<const TableSlice> load(const std::string& path, const SliceRequest& req);
  // From a table (or block) already in memory.
  static std::shared_ptr<const TableSlice> from_data(const TableData& t, const SliceRequest& req);

  // The curve of one pair class; r and u* must lie in the request's ranges (InputError otherwise).
  std::shared_ptr<const PairCurve> curve(double r, double ustar) const;

  const SliceRequest& request() const { return req_; }
  const std::vector<double>& ustar() const { return ustar_; }
  const std::vector<double>& r() const { return r_; }
  std::size_t n_gap() const { return n_gap_; }
  // Slice value of quantity q at (iu, ir, j) and the per-curve values at (iu, ir). The quantities
  // with in_log(q) are held as log x (all > 0, checked at load); dforce_ds, dvolume_ds as
  // d log F*/ds, d log V*/ds; the others (gap, energy, mu_Gamma, identity_residual) as they are.
  double value(int q, std::size_t iu, std::size_t ir, std::size_t j) const {
    return q_[static_cast<std::size_t>(q)][(iu * r_.size() + ir) * n_gap_ + j];
  }
  // Interpolated in log: F*, V* (= mu_Vw) and every other quantity that is positive for every
  // bridge and goes to zero only as a power of the bridge size (filling angles, neck radius,
  // area, mu_Ssw, mu_Saw = [2 nn_tr, nn_ax + nn_tr]): near-linear in log u* and log r, so their
  // worst Lagrange error over the default domain is 4-100x smaller than in the values themselves
  // (bench/lookup/tensor_accuracy). Not mu_Gamma: its components vanish inside the domain
  // (sin 2 delta at delta = 90 deg, cos(delta + theta) at delta + theta = 90 deg).
  static constexpr bool in_log(int q) {
    namespace ts = table_schema;
    return q == ts::kForce || q == ts::kVolume || q == ts::kMuVwAx || q == ts::kDelta1 || q == ts::kDelta2 ||
           q == ts::kNeckRadius || q == ts::kArea || q == ts::kMuSswAx || q == ts::kMuSswTr || q == ts::kMuSawAx ||
           q == ts::kMuSawTr;
  }
  double rupture_gap(std::size_t iu, std::size_t ir) const { return std::exp(rupture_[iu * r_.size() + ir]); }
  double min_gap(std::size_t iu, std::size_t ir) const { return min_gap_[iu * r_.size() + ir]; }
  const TableMetadata& metadata() const { return meta_; }
  // The certified error (TableCertificate::bound_in) of the part of the table this slice reads;
  // false when the table has no certificate.
  bool certified() const { return certified_; }
  const TableCertificate::PerQuantity& certified_error() const { return certified_error_; }

 private:
  TableSlice() = default;
  bool certified_ = false;
  TableCertificate::PerQuantity certified_error_{};
  SliceRequest req_;
  TableMetadata meta_;
  std::vector<double> ustar_, r_, log_u_, log_r_;
  std::size_t n_gap_ = 0;
  std::vector<double> rupture_, min_gap_;  // [n_u, n_r]: log(d_rupt) (interpolated in log), d_min
  std::array<std::vector<double>, table_schema::kNumQuantities> q_;  // [n_u, n_r, n_gap]
  friend struct SliceBuilder;
};

// Which index box of the file a request needs (throws InputError naming the range to add).
struct IndexBox {
  std::size_t iu0 = 0, nu = 0, it0 = 0, nt = 0, ir0 = 0, nr = 0;
};
IndexBox needed_box(const TableData& header, const SliceRequest& req);

// One wet pair, physical units outside, dimensionless curve inside. The scalars the hot loop
// needs and the pointer to the curve's segments are copied in, so an evaluation touches the
// PairBridge (contiguous in the caller's interaction array) and one 64-byte segment.
class PairBridge {
 public:
  PairBridge() = default;
  PairBridge(std::shared_ptr<const PairCurve> c, double larger_radius_m, double surface_tension)
      : keep_(std::move(c)), seg_(keep_->segments.data()), rupt_star_(keep_->rupture_gap),
        inv_range_(keep_->inv_range), x_max_(keep_->x_max), n_seg_(keep_->n_seg), last_seg_(keep_->last_seg),
        inv_r2_(1.0 / larger_radius_m), r2_(larger_radius_m),
        force_scale_(2.0 * 3.14159265358979323846 * surface_tension * larger_radius_m),
        rupture_gap_m_(keep_->rupture_gap * larger_radius_m) {}
  bool ruptured(double gap_m) const { return gap_m >= rupture_gap_m_; }
  double rupture_gap_m() const { return rupture_gap_m_; }
  double force_star(double gap_star) const {
    int i;
    double t;
    PairCurve::locate_segment(gap_star, rupt_star_, inv_range_, x_max_, n_seg_, last_seg_, i, t);
    return seg_[i].force(t);
  }
  double force_newton(double gap_m) const {
    int i;
    return PairCurve::force_newton_at(seg_, gap_m * inv_r2_, rupt_star_, inv_range_, x_max_, n_seg_, last_seg_,
                                      force_scale_, i);
  }
  void force_volume(double gap_m, double& force_n, double& volume_m3) const {
    int i;
    force_n = PairCurve::force_newton_at(seg_, gap_m * inv_r2_, rupt_star_, inv_range_, x_max_, n_seg_, last_seg_,
                                         force_scale_, i);
    double t;
    PairCurve::locate_segment(gap_m * inv_r2_, rupt_star_, inv_range_, x_max_, n_seg_, last_seg_, i, t);
    volume_m3 = seg_[i].volume(t) * r2_ * r2_ * r2_;
  }
  BridgeProperties properties(double gap_m) const { return keep_->properties(gap_m * inv_r2_); }
  const PairCurve& curve() const { return *keep_; }
  double larger_radius_m() const { return r2_; }
  double inverse_larger_radius() const { return inv_r2_; }
  double force_scale() const { return force_scale_; }  // 2 pi gamma R2 (N)

 private:
  std::shared_ptr<const PairCurve> keep_;
  const PairCurve::Segment* seg_ = nullptr;
  double rupt_star_ = 0, inv_range_ = 0, x_max_ = 1, n_seg_ = 1;
  int last_seg_ = 0;
  double inv_r2_ = 0, r2_ = 0, force_scale_ = 0, rupture_gap_m_ = 0;
};

// A wet scene: one material (gamma, theta), one capillary pressure at a time, radii in
// [radius_min, radius_max]. pair() caches one PairCurve per (R1, R2) class (thread-safe).
// set_capillary_pressure() rebuilds the slice (and clears the cache); pairs made before keep
// their old curve, so re-create them after a change of u_c. pair() may be called from several
// threads at once; set_capillary_pressure() must not run concurrently with pair(). The cache is
// keyed on the exact radii: with a continuous size distribution each pair gets its own curve
// (~1.5 KB at the default n_gap), which bench_lookup measures as the worst case. Curves that no
// bridge uses any more are dropped from the cache whenever it has doubled since the last sweep
// (at least kCacheSweepStart entries), so its size stays within twice the curves in use (plus
// that floor) however many bridges a long polydisperse run forms and breaks.
class SceneLookup {
 public:
  struct Scene {
    double surface_tension = 0.073;   // N/m
    double theta_deg = 0.0;
    double capillary_pressure = 0.0;  // u_c, Pa, > 0
    double radius_min = 0.0, radius_max = 0.0;  // m
    interp::Method method = interp::Method::kCubic;
  };
  SceneLookup(std::string table_path, const Scene& scene);
  void set_capillary_pressure(double u_c);
  PairBridge pair(double radius_a_m, double radius_b_m) const;
  const TableSlice& slice() const { return *slice_; }
  const Scene& scene() const { return scene_; }
  std::size_t cached_curves() const;  // diagnostic: entries in the pair-curve cache
  static constexpr std::size_t kCacheSweepStart = 4096;

 private:
  void rebuild();
  std::string path_;
  Scene scene_;
  std::shared_ptr<const TableSlice> slice_;
  mutable std::mutex mutex_;
  mutable std::map<std::pair<double, double>, std::shared_ptr<const PairCurve>> cache_;
  mutable std::size_t sweep_at_ = kCacheSweepStart;  // cache size that triggers the next sweep
};

}  // namespace munsat
