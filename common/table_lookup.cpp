#include "common/table_lookup.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <memory>
#include <type_traits>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "common/table_reader.hpp"

namespace munsat {

namespace ts = table_schema;
using interp::Method;
using interp::Stencil;

namespace {

std::vector<double> logs(const std::vector<double>& v) {
  std::vector<double> l(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) l[i] = std::log(v[i]);
  return l;
}

using interp::interval_nodes;

// Index range [first, end) covering every stencil of points in [lo, hi] (coordinates).
std::pair<std::size_t, std::size_t> range_nodes(const std::vector<double>& coord, double lo, double hi, Method m) {
  const std::size_t n = coord.size();
  const auto a = interval_nodes(interp::find_interval(coord, lo), n, m);
  const auto b = interval_nodes(interp::find_interval(coord, hi), n, m);
  return {a.first, b.first + b.second};
}

bool within(double x, double lo, double hi) {
  const double tol = 1e-12 * std::max({1.0, std::abs(lo), std::abs(hi)});
  return x >= lo - tol && x <= hi + tol;
}

TableData extract_block(const TableData& t, const IndexBox& b) {
  TableData o;
  o.meta = t.meta;
  o.ustar.assign(t.ustar.begin() + long(b.iu0), t.ustar.begin() + long(b.iu0 + b.nu));
  o.theta_deg.assign(t.theta_deg.begin() + long(b.it0), t.theta_deg.begin() + long(b.it0 + b.nt));
  o.r.assign(t.r.begin() + long(b.ir0), t.r.begin() + long(b.ir0 + b.nr));
  o.s = t.s;
  o.ustar_offset = t.ustar_offset + b.iu0;
  o.theta_offset = t.theta_offset + b.it0;
  o.r_offset = t.r_offset + b.ir0;
  o.allocate();
  for (std::size_t iu = 0; iu < b.nu; ++iu)
    for (std::size_t it = 0; it < b.nt; ++it)
      for (std::size_t ir = 0; ir < b.nr; ++ir) {
        const std::size_t cs = t.curve_index(b.iu0 + iu, b.it0 + it, b.ir0 + ir), cd = o.curve_index(iu, it, ir);
        o.rupture_gap[cd] = t.rupture_gap[cs];
        o.min_gap[cd] = t.min_gap[cs];
        o.status[cd] = t.status[cs];
        for (std::size_t j = 0; j < t.n_gap(); ++j) {
          for (std::size_t q = 0; q < ts::kNumQuantities; ++q)
            o.bridge[q][cd * o.n_gap() + j] = t.bridge[q][cs * t.n_gap() + j];
          o.valid[cd * o.n_gap() + j] = t.valid[cs * t.n_gap() + j];
        }
      }
  return o;
}


}  // namespace

IndexBox needed_box(const TableData& h, const SliceRequest& req) {
  const std::string table = h.meta.file.empty() ? std::string("the table") : "the table " + h.meta.file;
  const auto range_text = [](const std::vector<double>& a) { return fmt::format("[{:.6g}, {:.6g}]", a.front(), a.back()); };
  if (!(std::isfinite(req.theta_deg)) || !within(req.theta_deg, h.theta_deg.front(), h.theta_deg.back()))
    throw InputError("theta_deg", fmt::format("{:.6g}", req.theta_deg),
                     fmt::format("{} covers theta in {} deg: add {:.6g} to material.theta_deg in its spec", table,
                                 range_text(h.theta_deg), req.theta_deg));
  if (!(req.ustar_min > 0) || !(req.ustar_max >= req.ustar_min) || !std::isfinite(req.ustar_max))
    throw InputError("ustar range", fmt::format("[{:.6g}, {:.6g}]", req.ustar_min, req.ustar_max),
                     "0 < min <= max (u* = u_c R2/gamma)");
  if (!within(req.ustar_min, h.ustar.front(), h.ustar.back()) || !within(req.ustar_max, h.ustar.front(), h.ustar.back()))
    throw InputError("ustar range", fmt::format("[{:.6g}, {:.6g}]", req.ustar_min, req.ustar_max),
                     fmt::format("{} covers u* in {}: extend grid.ustar in its spec to cover [{:.6g}, {:.6g}] "
                                 "(u* = u_c R2/gamma for the scene's capillary pressure and radii)",
                                 table, range_text(h.ustar), req.ustar_min, req.ustar_max));
  if (!(req.r_min >= 1) || !(req.r_max >= req.r_min) || !std::isfinite(req.r_max))
    throw InputError("r range", fmt::format("[{:.6g}, {:.6g}]", req.r_min, req.r_max), "1 <= min <= max (r = R2/R1)");
  if (!within(req.r_min, h.r.front(), h.r.back()) || !within(req.r_max, h.r.front(), h.r.back()))
    throw InputError("r range", fmt::format("[{:.6g}, {:.6g}]", req.r_min, req.r_max),
                     fmt::format("{} covers r = R2/R1 in {}: extend grid.r in its spec to cover [{:.6g}, {:.6g}]",
                                 table, range_text(h.r), req.r_min, req.r_max));
  IndexBox b;
  const Stencil st = interp::make_stencil(h.theta_deg, std::clamp(req.theta_deg, h.theta_deg.front(), h.theta_deg.back()), req.method);
  b.it0 = st.first;
  b.nt = st.count;
  const auto lu = logs(h.ustar), lr = logs(h.r);
  const auto u = range_nodes(lu, std::log(req.ustar_min), std::log(req.ustar_max), req.method);
  const auto r = range_nodes(lr, std::log(req.r_min), std::log(req.r_max), req.method);
  b.iu0 = u.first;
  b.nu = u.second - u.first;
  b.ir0 = r.first;
  b.nr = r.second - r.first;
  return b;
}

struct SliceBuilder {
  // `blk` holds exactly the theta stencil and the u*, r index ranges of the request.
  static std::shared_ptr<const TableSlice> build(const TableData& blk, const SliceRequest& req, const TableData& whole,
                                                 const IndexBox& box) {
    std::shared_ptr<TableSlice> sl(new TableSlice());
    if (whole.cert.present) {
      sl->certified_ = true;
      sl->certified_error_ = whole.cert.bound_in(whole.n_u(), whole.n_t(), whole.n_r(), box.iu0, box.nu, box.it0, box.nt,
                                                 box.ir0, box.nr);
    }
    sl->req_ = req;
    sl->meta_ = blk.meta;
    sl->ustar_ = blk.ustar;
    sl->r_ = blk.r;
    sl->log_u_ = logs(blk.ustar);
    sl->log_r_ = logs(blk.r);
    sl->n_gap_ = blk.n_gap();
    const Stencil st = interp::make_stencil(blk.theta_deg, std::clamp(req.theta_deg, blk.theta_deg.front(), blk.theta_deg.back()), req.method);
    const std::size_t nu = blk.n_u(), nr = blk.n_r(), ng = blk.n_gap();
    const std::string file = blk.meta.file.empty() ? std::string("(table in memory)") : blk.meta.file;
    for (std::size_t iu = 0; iu < nu; ++iu)
      for (std::size_t k = 0; k < st.count; ++k)
        for (std::size_t ir = 0; ir < nr; ++ir) {
          const std::size_t c = blk.curve_index(iu, st.first + k, ir);
          bool ok = blk.status[c] != int(ts::CurveStatus::kFailed) && blk.rupture_gap[c] > 0;
          for (std::size_t j = 0; j < ng && ok; ++j) {
            ok = blk.valid[c * ng + j] != 0;
            for (std::size_t q = 0; q < ts::kNumQuantities && ok; ++q)
              ok = !TableSlice::in_log(int(q)) || blk.bridge[q][c * ng + j] > 0;
          }
          if (!ok)
            throw FileFormatError(file, std::string(ts::kBridgeValid),
                                  fmt::format("the curve u* = {:.6g}, theta = {:.6g} deg, r = {:.6g} that this scene "
                                              "needs has unsolved points (valid = 0 / status failed / a non-positive "
                                              "F*, V*, filling angle, area or tensor): regenerate the "
                                              "table or move the scene off it",
                                              blk.ustar[iu], blk.theta_deg[st.first + k], blk.r[ir]));
        }
    sl->rupture_.assign(nu * nr, 0.0);
    sl->min_gap_.assign(nu * nr, 0.0);
    for (auto& q : sl->q_) q.assign(nu * nr * ng, 0.0);
    for (std::size_t iu = 0; iu < nu; ++iu)
      for (std::size_t ir = 0; ir < nr; ++ir) {
        double dr = 0, dm = 0;
        for (std::size_t k = 0; k < st.count; ++k) {
          const std::size_t c = blk.curve_index(iu, st.first + k, ir);
          dr += st.w[k] * std::log(blk.rupture_gap[c]);  // log d_rupt: smooth, near-linear in log u*
          dm += st.w[k] * blk.min_gap[c];
        }
        sl->rupture_[iu * nr + ir] = dr;
        sl->min_gap_[iu * nr + ir] = dm;
        for (std::size_t q = 0; q < ts::kNumQuantities; ++q)
          for (std::size_t j = 0; j < ng; ++j) {
            double v = 0;
            for (std::size_t k = 0; k < st.count; ++k) {
              const std::size_t p = blk.point_index(iu, st.first + k, ir, j);
              double x = blk.bridge[q][p];
              // positive quantities in log (TableSlice::in_log), the s-derivatives of F*, V* as
              // d log X/ds.
              if (TableSlice::in_log(int(q))) x = std::log(x);
              if (q == ts::kDForceDs) x /= blk.bridge[ts::kForce][p];
              if (q == ts::kDVolumeDs) x /= blk.bridge[ts::kVolume][p];
              v += st.w[k] * x;
            }
            sl->q_[q][(iu * nr + ir) * ng + j] = v;
          }
      }
    return sl;
  }
};

std::shared_ptr<const TableSlice> TableSlice::load(const TableFile& file, const SliceRequest& req) {
  const IndexBox b = needed_box(file.header(), req);
  const TableData blk = file.read_block(b.iu0, b.nu, b.it0, b.nt, b.ir0, b.nr);
  return SliceBuilder::build(blk, req, file.header(), b);
}

std::shared_ptr<const TableSlice> TableSlice::load(const std::string& path, const SliceRequest& req) {
  TableFile f(path);
  return load(f, req);
}

std::shared_ptr<const TableSlice> TableSlice::from_data(const TableData& t, const SliceRequest& req) {
  const IndexBox b = needed_box(t, req);
  return SliceBuilder::build(extract_block(t, b), req, t, b);
}

std::shared_ptr<const PairCurve> TableSlice::curve(double r, double ustar) const {
  if (!within(r, req_.r_min, req_.r_max))
    throw InputError("r", fmt::format("{:.10g}", r), fmt::format("within the slice's r range [{:.10g}, {:.10g}]", req_.r_min, req_.r_max));
  if (!within(ustar, req_.ustar_min, req_.ustar_max))
    throw InputError("ustar", fmt::format("{:.10g}", ustar),
                     fmt::format("within the slice's u* range [{:.10g}, {:.10g}]", req_.ustar_min, req_.ustar_max));
  auto c = std::make_shared<PairCurve>();
  c->r = r;
  c->ustar = ustar;
  c->theta_deg = req_.theta_deg;
  const double lu = std::clamp(std::log(ustar), log_u_.front(), log_u_.back());
  const double lr = std::clamp(std::log(r), log_r_.front(), log_r_.back());
  c->stencil_u = interp::make_stencil(log_u_, lu, req_.method);
  c->stencil_r = interp::make_stencil(log_r_, lr, req_.method);
  const Stencil& su = c->stencil_u;
  const Stencil& sr = c->stencil_r;
  const std::size_t ng = n_gap_, nr = r_.size();
  auto collapse = [&](auto&& at) {
    double v = 0;
    for (std::size_t a = 0; a < su.count; ++a)
      for (std::size_t b = 0; b < sr.count; ++b) v += su.w[a] * sr.w[b] * at(su.first + a, sr.first + b);
    return v;
  };
  c->rupture_gap = std::exp(collapse([&](std::size_t iu, std::size_t ir) { return rupture_[iu * nr + ir]; }));
  c->min_gap = collapse([&](std::size_t iu, std::size_t ir) { return min_gap_[iu * nr + ir]; });
  const double range = c->rupture_gap - c->min_gap;
  c->inv_range = 1.0 / range;
  c->x_max = c->min_gap < 0 ? c->rupture_gap / range : 1.0;
  c->n_seg = double(ng - 1);
  c->last_seg = int(ng) - 2;
  std::vector<double> f(ng), df(ng), v(ng), dv(ng);
  for (std::size_t j = 0; j < ng; ++j) {
    auto q = [&](int qi) { return collapse([&](std::size_t iu, std::size_t ir) { return value(qi, iu, ir, j); }); };
    f[j] = std::exp(q(ts::kForce));
    v[j] = std::exp(q(ts::kVolume));
    df[j] = f[j] * q(ts::kDForceDs);
    dv[j] = v[j] * q(ts::kDVolumeDs);
  }
  const double h = 1.0 / c->n_seg;
  c->segments.resize(ng - 1);
  for (std::size_t j = 0; j + 1 < ng; ++j) {
    if (req_.method == Method::kCubic) {
      c->segments[j].force = interp::hermite(f[j], f[j + 1], df[j] * h, df[j + 1] * h);
      c->segments[j].volume = interp::hermite(v[j], v[j + 1], dv[j] * h, dv[j + 1] * h);
    } else {
      c->segments[j].force = interp::linear_segment(f[j], f[j + 1]);
      c->segments[j].volume = interp::linear_segment(v[j], v[j + 1]);
    }
  }
  c->slice = shared_from_this();
  return c;
}

namespace {

// The quantities properties() interpolates with an s-stencil (F* and V* come from the segments).
constexpr std::array<int, 12> kStencilQuantities = {
    ts::kDelta1,  ts::kDelta2,  ts::kNeckRadius, ts::kArea,      ts::kEnergy,     ts::kMuSswAx,
    ts::kMuSswTr, ts::kMuSawAx, ts::kMuSawTr,    ts::kMuGammaAx, ts::kMuGammaTr, ts::kIdentityResidual};
constexpr std::size_t kNumStencilQuantities = kStencilQuantities.size();

// Quantity q of the slice at s node j, collapsed along u* and r with the curve's stencils (in the
// slice's interpolation space: log for TableSlice::in_log). One out-of-line function, so that
// PairCurve::properties and PreparedPairCurve compute every node with the same instructions.
[[gnu::noinline]] double collapsed_node(const PairCurve& c, int q, std::size_t j) {
  const TableSlice& sl = *c.slice;
  const Stencil &su = c.stencil_u, &sr = c.stencil_r;
  double v = 0;
  for (std::size_t a = 0; a < su.count; ++a)
    for (std::size_t b = 0; b < sr.count; ++b) v += su.w[a] * sr.w[b] * sl.value(q, su.first + a, sr.first + b, j);
  return v;
}

// The s-stencil of segment seg at local coordinate t: "linear" its two ends; "cubic" Lagrange
// through the interval_nodes() of the uniform s axis (tau = position in node spacings from the
// stencil's first node; exact at a node: weight 1 there, 0 elsewhere).
// Lagrange weights w[0..count) at tau of the nodes 0, 1, ..., count - 1:
// w_a = prod_{b != a} (tau - b) / prod_{b != a} (a - b); the denominators are exact integers,
// +-a! (count - 1 - a)!, and the numerators products of the prefix and suffix factors. Count is
// a std::size_t or a std::integral_constant (the same code, unrolled).
template <class Count>
void lagrange_uniform(Count count, double tau, double* w) {
  static_assert(interp::kCrossPoints == 6, "kFactorial lists 0! .. 5!");
  constexpr double kFactorial[interp::kCrossPoints] = {1, 1, 2, 6, 24, 120};
  double prefix[interp::kCrossPoints], suffix[interp::kCrossPoints];
  prefix[0] = 1.0;
  for (std::size_t a = 1; a < count; ++a) prefix[a] = prefix[a - 1] * (tau - double(a - 1));
  suffix[count - 1] = 1.0;
  for (std::size_t a = count - 1; a > 0; --a) suffix[a - 1] = suffix[a] * (tau - double(a));
  for (std::size_t a = 0; a < count; ++a) {
    const double den = kFactorial[a] * kFactorial[count - 1 - a];
    w[a] = ((count - 1 - a) % 2 ? -prefix[a] * suffix[a] : prefix[a] * suffix[a]) / den;
  }
}

Stencil s_stencil(int seg, double t, std::size_t n_gap, Method m) {
  Stencil st;
  if (m == Method::kLinear) {
    st.first = std::size_t(seg);
    st.count = 2;
    st.w = {1.0 - t, t, 0.0, 0.0, 0.0, 0.0};
    return st;
  }
  const auto [first, count] = interval_nodes(std::size_t(seg), n_gap, m);
  st.first = first;
  st.count = count;
  const double tau = (double(seg) - double(first)) + t;
  if (count == interp::kCrossPoints)  // the usual stencil: the same operations, unrolled
    lagrange_uniform(std::integral_constant<std::size_t, interp::kCrossPoints>{}, tau, st.w.data());
  else
    lagrange_uniform(count, tau, st.w.data());
  return st;
}

// What a record takes from its curve besides the node values (PairCurve and PreparedPairCurve
// hold the same doubles).
struct RecordFrame {
  double r, theta_deg, ustar, n_seg, rupture_gap, min_gap;
  const PairCurve::Segment* segments;
};

// The record at (seg, t) from the node values of the stencil: nodes[k * kRow + i] is quantity
// kStencilQuantities[i] at s node ss.first + k (the quantities of one node side by side, so the
// 12 sums run in SIMD lanes; each is still w[0] x[0] + w[1] x[1] + ... in node order).
BridgeProperties assemble(const RecordFrame& c, int seg, double t, const Stencil& ss, const double* nodes) {
  constexpr std::size_t kRow = PreparedPairCurve::kRow;
  static_assert(kRow == kNumStencilQuantities);
  double q[kRow] = {};
  if (ss.count == interp::kCrossPoints) {  // the usual stencil, unrolled (the same sums)
    for (std::size_t k = 0; k < interp::kCrossPoints; ++k)
      for (std::size_t i = 0; i < kRow; ++i) q[i] += ss.w[k] * nodes[k * kRow + i];
  } else {
    for (std::size_t k = 0; k < ss.count; ++k)
      for (std::size_t i = 0; i < kRow; ++i) q[i] += ss.w[k] * nodes[k * kRow + i];
  }
  for (std::size_t i = 0; i < kRow; ++i)
    if (TableSlice::in_log(kStencilQuantities[i])) q[i] = std::exp(q[i]);
  BridgeProperties p;
  p.r = c.r;
  p.theta_deg = c.theta_deg;
  p.ustar = c.ustar;
  p.gap = table_schema::gap_from_s((double(seg) + t) / c.n_seg, c.rupture_gap, c.min_gap);
  if (std::abs(p.gap) < 1e-15) p.gap = 0.0;
  const PairCurve::Segment& sg = c.segments[std::size_t(seg)];
  p.force = sg.force(t);
  p.volume = sg.volume(t);
  p.delta1_deg = q[0];
  p.delta2_deg = q[1];
  p.neck_radius = q[2];
  p.area = q[3];
  p.energy = q[4];
  p.rupture_gap = c.rupture_gap;
  p.mu_Vw = {p.volume, p.volume};
  p.mu_Ssw = {q[5], q[6]};
  p.mu_Saw = {q[7], q[8]};
  p.mu_Gamma = {q[9], q[10]};
  p.identity_residual = q[11];
  return p;
}

}  // namespace

BridgeProperties PairCurve::properties(double gap_star) const {
  int seg;
  double t;
  locate(gap_star, seg, t);
  const Stencil ss = s_stencil(seg, t, slice->n_gap(), slice->request().method);
  constexpr std::size_t kRow = PreparedPairCurve::kRow;
  double nodes[interp::kCrossPoints * kRow];
  for (std::size_t k = 0; k < ss.count; ++k)
    for (std::size_t i = 0; i < kRow; ++i)
      nodes[k * kRow + i] = collapsed_node(*this, kStencilQuantities[i], ss.first + k);
  const RecordFrame frame{r, theta_deg, ustar, n_seg, rupture_gap, min_gap, segments.data()};
  return assemble(frame, seg, t, ss, nodes);
}

PreparedPairCurve::PreparedPairCurve(std::shared_ptr<const PairCurve> curve, std::pmr::memory_resource* memory)
    : curve_(std::move(curve)), memory_(memory) {
  const PairCurve& c = *curve_;
  const std::size_t ng = c.slice->n_gap(), segment_bytes = c.segments.size() * sizeof(PairCurve::Segment);
  static_assert(sizeof(PairCurve::Segment) == 64);
  block_bytes_ = segment_bytes + ng * kRow * sizeof(double);
  block_ = memory_->allocate(block_bytes_, 64);
  auto* segments = static_cast<PairCurve::Segment*>(block_);
  std::uninitialized_copy(c.segments.begin(), c.segments.end(), segments);
  double* nodes = reinterpret_cast<double*>(static_cast<char*>(block_) + segment_bytes);
  for (std::size_t j = 0; j < ng; ++j)
    for (std::size_t i = 0; i < kRow; ++i) nodes[j * kRow + i] = collapsed_node(c, kStencilQuantities[i], j);
  segments_ = segments;
  nodes_ = nodes;
  rupture_gap_ = c.rupture_gap;
  inv_range_ = c.inv_range;
  x_max_ = c.x_max;
  n_seg_ = c.n_seg;
  last_seg_ = c.last_seg;
  n_gap_ = int(ng);
  method_ = c.slice->request().method;
  const std::size_t rows = method_ == Method::kLinear ? 2 : interp::interval_nodes(0, ng, method_).second;
  stencil_bytes_ = int(rows * kRow * sizeof(double));
  min_gap_ = c.min_gap;
  r_ = c.r;
  theta_deg_ = c.theta_deg;
  ustar_ = c.ustar;
}

PreparedPairCurve::PreparedPairCurve(PreparedPairCurve&& o) noexcept
    : segments_(o.segments_), nodes_(o.nodes_), rupture_gap_(o.rupture_gap_), inv_range_(o.inv_range_),
      x_max_(o.x_max_), n_seg_(o.n_seg_), last_seg_(o.last_seg_), n_gap_(o.n_gap_), stencil_bytes_(o.stencil_bytes_),
      method_(o.method_), min_gap_(o.min_gap_), r_(o.r_), theta_deg_(o.theta_deg_), ustar_(o.ustar_),
      curve_(std::move(o.curve_)), memory_(o.memory_), block_(o.block_), block_bytes_(o.block_bytes_) {
  o.block_ = nullptr;
}

PreparedPairCurve::~PreparedPairCurve() {
  if (block_) memory_->deallocate(block_, block_bytes_, 64);
}

BridgeProperties PreparedPairCurve::properties(const Location& at) const {
  const Stencil ss = s_stencil(at.seg, at.t, std::size_t(n_gap_), method_);
  const RecordFrame frame{r_, theta_deg_, ustar_, n_seg_, rupture_gap_, min_gap_, segments_};
  return assemble(frame, at.seg, at.t, ss, nodes_ + ss.first * kRow);
}

SceneLookup::SceneLookup(std::string table_path, const Scene& scene) : path_(std::move(table_path)), scene_(scene) {
  rebuild();
}

void SceneLookup::set_capillary_pressure(double u_c) {
  scene_.capillary_pressure = u_c;
  rebuild();
}

void SceneLookup::rebuild() {
  const Scene& s = scene_;
  if (!(s.surface_tension > 0)) throw InputError("surface_tension", fmt::format("{}", s.surface_tension), "> 0 (N/m)");
  if (!(s.capillary_pressure > 0))
    throw InputError("capillary_pressure", fmt::format("{}", s.capillary_pressure), "> 0 (Pa; the table is for suction u_c > 0)");
  if (!(s.radius_min > 0) || !(s.radius_max >= s.radius_min))
    throw InputError("radius range", fmt::format("[{}, {}]", s.radius_min, s.radius_max), "0 < min <= max (m)");
  SliceRequest req;
  req.theta_deg = s.theta_deg;
  req.ustar_min = s.capillary_pressure * s.radius_min / s.surface_tension;
  req.ustar_max = s.capillary_pressure * s.radius_max / s.surface_tension;
  req.r_min = 1.0;
  req.r_max = s.radius_max / s.radius_min;
  req.method = s.method;
  auto sl = TableSlice::load(path_, req);
  std::lock_guard<std::mutex> lk(mutex_);
  slice_ = std::move(sl);
  cache_.clear();
  sweep_at_ = kCacheSweepStart;
}

PairBridge SceneLookup::pair(double radius_a_m, double radius_b_m) const {
  const double r2 = std::max(radius_a_m, radius_b_m), r1 = std::min(radius_a_m, radius_b_m);
  std::shared_ptr<const PairCurve> c;
  {
    std::lock_guard<std::mutex> lk(mutex_);
    auto it = cache_.find({r1, r2});
    if (it != cache_.end()) c = it->second;
  }
  if (!c) {
    const double r = std::clamp(r2 / r1, slice_->request().r_min, slice_->request().r_max);
    const double u = std::clamp(scene_.capillary_pressure * r2 / scene_.surface_tension, slice_->request().ustar_min,
                                slice_->request().ustar_max);
    if (r2 < scene_.radius_min * (1 - 1e-12) || r2 > scene_.radius_max * (1 + 1e-12) ||
        r1 < scene_.radius_min * (1 - 1e-12))
      throw InputError("pair radii", fmt::format("({}, {})", radius_a_m, radius_b_m),
                       fmt::format("within the scene's radius range [{}, {}] m", scene_.radius_min, scene_.radius_max));
    c = slice_->curve(r, u);
    std::lock_guard<std::mutex> lk(mutex_);
    cache_.emplace(std::make_pair(r1, r2), c);
    if (cache_.size() >= sweep_at_) {
      // drop the curves only the cache holds (no bridge uses them; nobody can take one without
      // the mutex); `c` is held here, so the new entry stays
      for (auto it = cache_.begin(); it != cache_.end();) it = it->second.use_count() == 1 ? cache_.erase(it) : std::next(it);
      sweep_at_ = std::max(kCacheSweepStart, 2 * cache_.size());
    }
  }
  return PairBridge(c, r2, scene_.surface_tension);
}

std::size_t SceneLookup::cached_curves() const {
  std::lock_guard<std::mutex> lk(mutex_);
  return cache_.size();
}

}  // namespace munsat
