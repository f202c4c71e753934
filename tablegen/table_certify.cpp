// Certificate of a table: its lookup against direct solves off the nodes of each axis (method
// notes in table_certify.hpp and common/table_certificate.hpp).
#include "tablegen/table_certify.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "common/interpolation.hpp"
#include "common/table_lookup.hpp"

namespace munsat::tablegen {

namespace ts = table_schema;
namespace cf = certificate;
using PerQuantity = TableCertificate::PerQuantity;

CurveStore::CurveStore(double rel_tol, std::size_t n_gap, bool with_checks)
    : rel_tol_(rel_tol), n_gap_(n_gap), with_checks_(with_checks) {
  auto uniform = [](std::size_t m) {
    std::vector<double> s(m + 1);
    for (std::size_t k = 0; k <= m; ++k) s[k] = double(k) / double(m);
    s.back() = 1.0;
    return s;
  };
  s_nodes_ = uniform(n_gap - 1);
  s_ext_ = uniform(2 * (n_gap - 1));
}

void CurveStore::solve(const std::vector<CurveKey>& keys, Kind kind,
                       const std::function<void(std::size_t, std::size_t)>& progress) {
  const bool midpoints = kind == Kind::kNode && with_checks_;
  std::vector<CurveKey> todo;
  for (const auto& k : keys) {
    auto it = map_.find(k);
    if (it == map_.end() || (midpoints && !it->second.midpoints)) todo.push_back(k);
  }
  std::sort(todo.begin(), todo.end());
  todo.erase(std::unique(todo.begin(), todo.end()), todo.end());
  std::vector<std::unique_ptr<const CurveSolution>> out(todo.size());
  std::vector<std::size_t> solves(todo.size(), 0);
  std::atomic<std::size_t> done{0};
  std::mutex print_mutex;
  const std::size_t n = todo.size();
  const std::span<const double> band = with_checks_ ? std::span<const double>(cf::kFoldBand) : std::span<const double>();
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t i = 0; i < n; ++i) {
    const CurveKey& k = todo[i];
    out[i] = std::make_unique<const CurveSolution>(
        solve_curve({k.r, k.theta_deg, k.ustar}, rel_tol_, midpoints ? s_ext_ : s_nodes_, band, &solves[i]));
    const std::size_t d = done.fetch_add(1) + 1;
    if (progress) {
      std::unique_lock<std::mutex> lk(print_mutex, std::try_to_lock);
      if (lk.owns_lock()) progress(d, n);
    }
  }
  if (progress && n) progress(n, n);
  for (std::size_t i = 0; i < n; ++i) {
    solves_ += solves[i];
    map_[todo[i]] = Entry{std::move(out[i]), midpoints};
  }
}

const CurveSolution& CurveStore::at(const CurveKey& k) const {
  auto it = map_.find(k);
  if (it == map_.end())
    throw std::out_of_range(fmt::format("curve theta={} u*={} r={} not solved", k.theta_deg, k.ustar, k.r));
  return *it->second.curve;
}

TableData assemble_table(const Grid& g, const CurveStore& store, const TableMetadata& meta,
                         std::vector<std::string>& problems) {
  TableData t;
  t.meta = meta;
  t.ustar = g.ustar;
  t.theta_deg = g.theta_deg;
  t.r = g.r;
  t.s.resize(store.n_gap());
  for (std::size_t j = 0; j < t.s.size(); ++j) t.s[j] = double(j) / double(t.s.size() - 1);
  t.s.back() = 1.0;
  t.allocate();
  for (std::size_t iu = 0; iu < t.n_u(); ++iu)
    for (std::size_t it = 0; it < t.n_t(); ++it)
      for (std::size_t ir = 0; ir < t.n_r(); ++ir) {
        const CurveSolution& c = store.at({t.theta_deg[it], t.ustar[iu], t.r[ir]});
        store_curve(t, iu, it, ir, c, store.node_point(c, 1));
        if (!c.problem.empty()) problems.push_back(c.problem);
      }
  return t;
}

namespace {

enum class Coord { kLinear, kLog };

// Check positions (values, not coordinates) of every cell of an axis: [cell][0..1].
std::vector<std::vector<double>> cell_positions(const std::vector<double>& v, Coord coord) {
  const std::size_t n = v.size();
  std::vector<double> c(n);
  for (std::size_t i = 0; i < n; ++i) c[i] = coord == Coord::kLog ? std::log(v[i]) : v[i];
  auto value = [&](double x) { return coord == Coord::kLog ? std::exp(x) : x; };
  std::vector<std::vector<double>> out(n > 1 ? n - 1 : 0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double a = c[i], b = c[i + 1], h = b - a, mid = 0.5 * (a + b);
    out[i].push_back(value(mid));
    const auto [first, count] = interp::interval_nodes(i, n, interp::Method::kCubic);
    double best = mid, best_w = -1.0;
    constexpr int kSamples = 256;
    for (int k = 1; k < kSamples; ++k) {
      const double x = a + h * double(k) / kSamples;
      double w = 1.0;
      for (std::size_t m = 0; m < count; ++m) w *= x - c[first + m];
      if (std::abs(w) > best_w) best_w = std::abs(w), best = x;
    }
    if (std::abs(best - mid) > 0.1 * h) out[i].push_back(value(best));
  }
  return out;
}

struct Errors {
  PerQuantity worst{}, sum2{};
  double points = 0;
  void merge(const Errors& o) {
    for (std::size_t q = 0; q < cf::kNumQuantities; ++q) {
      worst[q] = std::max(worst[q], o.worst[q]);
      sum2[q] += o.sum2[q];
    }
    points += o.points;
  }
};

// The check curve's own interpolation in s: a one-curve table from the direct solution's values at
// the table's s nodes, looked up as the table is (cubic Hermite in s). Its error against the
// direct solution off the s nodes is the gap axis' part, which the gap axis measures itself.
std::shared_ptr<const PairCurve> own_curve(const CurveSolution& d, const CurveKey& k, const CurveStore& store,
                                           const TableData& t) {
  TableData one;
  one.meta = t.meta;
  one.ustar = {k.ustar};
  one.theta_deg = {k.theta_deg};
  one.r = {k.r};
  one.s = t.s;
  one.allocate();
  store_curve(one, 0, 0, 0, d, store.node_point(d, 1));
  SliceRequest req;
  req.theta_deg = k.theta_deg;
  req.ustar_min = req.ustar_max = k.ustar;
  req.r_min = req.r_max = k.r;
  req.method = interp::Method::kCubic;
  return TableSlice::from_data(one, req)->curve(k.r, k.ustar);
}

// Lookup curve vs direct curve at the direct points `ks` (indices into the direct solution). With
// `own` (the check curve's own s-interpolation), the points off the s nodes (the near-fold ones)
// are compared with it instead, so that only the error of the axis under test is counted; errors
// stay relative to the direct values.
Errors compare(const PairCurve& c, const CurveSolution& d, const std::vector<std::size_t>& ks,
               const PairCurve* own = nullptr) {
  Errors e;
  if (d.status == int(ts::CurveStatus::kFailed) || !(d.rupture_gap > 0)) return e;
  const double er = std::abs(c.rupture_gap - d.rupture_gap) / d.rupture_gap;
  e.worst[cf::kRupture] = er;
  e.sum2[cf::kRupture] = er * er;
  std::size_t n = 0;
  for (std::size_t k : ks) {
    if (!d.valid[k]) continue;
    const double gap = d.value(k, ts::kGap), f = d.value(k, ts::kForce);
    const BridgeProperties l = c.properties(gap);
    const double identity_scale = 2.0 * std::numbers::pi * f * (1.0 / c.r + 1.0 + gap);
    // Reference values: the direct ones, or at the near-fold points the check curve's own lookup.
    std::array<double, 8> ref{f,
                              d.value(k, ts::kVolume),
                              d.value(k, ts::kMuSswAx),
                              d.value(k, ts::kMuSswTr),
                              d.value(k, ts::kMuSawAx),
                              d.value(k, ts::kMuSawTr),
                              d.value(k, ts::kMuGammaAx),
                              d.value(k, ts::kMuGammaTr)};
    if (own && k >= d.n_s) {
      const BridgeProperties o = own->properties(gap);
      ref = {o.force, o.volume, o.mu_Ssw.axial, o.mu_Ssw.transverse, o.mu_Saw.axial, o.mu_Saw.transverse,
             o.mu_Gamma.axial, o.mu_Gamma.transverse};
    }
    auto rel = [&](double a, double b, int qd) { return std::abs(a - b) / std::abs(d.value(k, qd)); };
    const PerQuantity x{rel(l.force, ref[0], ts::kForce),
                        rel(l.volume, ref[1], ts::kVolume),
                        0.0,
                        rel(l.mu_Ssw.axial, ref[2], ts::kMuSswAx),
                        rel(l.mu_Ssw.transverse, ref[3], ts::kMuSswTr),
                        rel(l.mu_Saw.axial, ref[4], ts::kMuSawAx),
                        rel(l.mu_Saw.transverse, ref[5], ts::kMuSawTr),
                        std::abs(l.mu_Gamma.axial - ref[6]) / identity_scale,
                        std::abs(l.mu_Gamma.transverse - ref[7]) / identity_scale};
    for (std::size_t q = 0; q < cf::kNumQuantities; ++q) {
      if (q == cf::kRupture) continue;
      const double v = std::isfinite(x[q]) ? x[q] : 1.0;
      e.worst[q] = std::max(e.worst[q], v);
      e.sum2[q] += v * v;
    }
    ++n;
  }
  // rms of d_rupt counts curves, the others points: scale the curve's d_rupt term to its points.
  e.sum2[cf::kRupture] *= double(std::max<std::size_t>(n, 1));
  e.points = double(n);
  return e;
}

double ratio(const PerQuantity& worst, const PerQuantity& weight) {
  double r = 0.0;
  for (std::size_t q = 0; q < cf::kNumQuantities; ++q) r = std::max(r, worst[q] * weight[q]);
  return r;
}

}  // namespace

GridSample every_other(const Grid& g) {
  auto pick = [](std::size_t n) {
    std::vector<char> v(n, 0);
    for (std::size_t i = 0; i < n; i += 2) v[i] = 1;
    if (n) v.back() = 1;
    return v;
  };
  return {pick(g.theta_deg.size()), pick(g.ustar.size()), pick(g.r.size())};
}

namespace {
// The nodes of one axis a check uses.
std::vector<double> sampled(const std::vector<double>& axis, const std::vector<char>& pick) {
  std::vector<double> out;
  for (std::size_t i = 0; i < axis.size(); ++i)
    if (GridSample::picked(pick, i)) out.push_back(axis[i]);
  return out;
}
}  // namespace

std::vector<CurveKey> check_keys(const Grid& g, const GridSample& sample) {
  std::vector<CurveKey> keys;
  const auto pt = cell_positions(g.theta_deg, Coord::kLinear), pu = cell_positions(g.ustar, Coord::kLog),
             pr = cell_positions(g.r, Coord::kLog);
  const auto st = sampled(g.theta_deg, sample.theta), su = sampled(g.ustar, sample.ustar),
             sr = sampled(g.r, sample.r);
  for (const auto& cell : pt)
    for (double th : cell)
      for (double u : su)
        for (double r : sr) keys.push_back({th, u, r});
  for (const auto& cell : pu)
    for (double u : cell)
      for (double th : st)
        for (double r : sr) keys.push_back({th, u, r});
  for (const auto& cell : pr)
    for (double r : cell)
      for (double th : st)
        for (double u : su) keys.push_back({th, u, r});
  return keys;
}

Certification certify(const TableData& t, const Grid& g, const CurveStore& store, const PerQuantity& weight,
                      const GridSample& sample) {
  Certification out;
  if (!store.with_checks()) throw std::logic_error("certify: the store has no check points");
  TableCertificate& cert = out.cert;
  const std::size_t nu = t.n_u(), nt = t.n_t(), nr = t.n_r(), nq = cf::kNumQuantities;
  const std::size_t ng = store.n_gap(), nb = cf::kFoldBand.size();
  // Direct points compared: the table's s nodes off the fold (or the s midpoints of a node curve,
  // for the gap axis) and the near-fold points.
  auto points_of = [&](const CurveSolution& d, bool midpoints) {
    std::vector<std::size_t> ks;
    if (midpoints) {
      if (d.n_s != 2 * ng - 1) throw std::logic_error("certify: a node curve without its s midpoints");
      for (std::size_t k = 1; k < d.n_s; k += 2) ks.push_back(k);
    } else {
      for (std::size_t j = 1; j < ng; ++j) ks.push_back(store.node_point(d, j));
    }
    for (std::size_t b = 0; b < nb; ++b) ks.push_back(d.n_s + b);
    return ks;
  };

  const auto pt = cell_positions(g.theta_deg, Coord::kLinear), pu = cell_positions(g.ustar, Coord::kLog),
             pr = cell_positions(g.r, Coord::kLog);
  const auto sizes = TableCertificate::cell_shape_size(nu, nt, nr);
  for (std::size_t a = 0; a < cf::kNumAxes; ++a) cert.cells[a].assign(sizes[a], 0.0);
  cert.grid_shape = {nu, nt, nr};
  for (std::size_t a = 0; a < 3; ++a) out.cells[a].assign(a == 0 ? pt.size() : a == 1 ? pu.size() : pr.size(), 0.0);

  // One slice per theta (check position or node) over the whole u*, r range.
  auto slice_at = [&](double theta) {
    SliceRequest req;
    req.theta_deg = theta;
    req.ustar_min = t.ustar.front();
    req.ustar_max = t.ustar.back();
    req.r_min = t.r.front();
    req.r_max = t.r.back();
    req.method = interp::Method::kCubic;
    return TableSlice::from_data(t, req);
  };
  // Tasks: (axis, cell, position, node slice) -> errors per node of the other axes.
  struct Task {
    int axis;
    std::size_t cell;
    double pos;
    std::size_t it;  // theta node for the u*, r and gap axes
  };
  std::vector<Task> tasks;
  for (std::size_t i = 0; i < pt.size(); ++i)
    for (double x : pt[i]) tasks.push_back({cf::kTheta, i, x, 0});
  const auto in_sample = &GridSample::picked;
  for (std::size_t it = 0; it < nt; ++it) {
    if (!in_sample(sample.theta, it)) continue;
    for (std::size_t i = 0; i < pu.size(); ++i)
      for (double x : pu[i]) tasks.push_back({cf::kUstar, i, x, it});
    for (std::size_t i = 0; i < pr.size(); ++i)
      for (double x : pr[i]) tasks.push_back({cf::kRatio, i, x, it});
    tasks.push_back({cf::kGapAxis, 0, 0.0, it});
  }
  try {
    std::vector<std::shared_ptr<const TableSlice>> node_slices(nt);
    std::vector<std::shared_ptr<const TableSlice>> task_slices(tasks.size());
    const long n_nodes = long(nt);
#pragma omp parallel for schedule(dynamic, 1)
    for (long it = 0; it < n_nodes; ++it) node_slices[std::size_t(it)] = slice_at(t.theta_deg[std::size_t(it)]);
    std::vector<Errors> axis_errors(tasks.size());
    std::vector<std::vector<std::pair<std::size_t, PerQuantity>>> task_cells(tasks.size());
    std::vector<std::size_t> failed(tasks.size(), 0);
    std::vector<double> task_ratio(tasks.size(), 0.0);
    std::vector<std::string> failure(tasks.size());
    const long n_tasks = long(tasks.size());
#pragma omp parallel for schedule(dynamic, 1)
    for (long ti = 0; ti < n_tasks; ++ti) {
      const Task& task = tasks[std::size_t(ti)];
      try {
        const auto sl = task.axis == cf::kTheta ? slice_at(task.pos) : node_slices[task.it];
        auto record = [&](std::size_t cell_index, const Errors& e) {
          task_cells[std::size_t(ti)].push_back({cell_index, e.worst});
          axis_errors[std::size_t(ti)].merge(e);
          task_ratio[std::size_t(ti)] = std::max(task_ratio[std::size_t(ti)], ratio(e.worst, weight));
        };
        auto check = [&](double theta, double u, double r, bool midpoints) {
          const CurveKey key{theta, u, r};
          const CurveSolution& d = store.at(key);
          if (d.status == int(ts::CurveStatus::kFailed)) {
            ++failed[std::size_t(ti)];
            return Errors{};
          }
          // Off the nodes of theta, u* or r: the near-fold points against the check curve's own
          // s-interpolation (the gap axis' share is the gap axis' own check).
          bool nodes_valid = d.rupture_gap > 0;
          for (std::size_t j = 0; j < ng && nodes_valid; ++j) nodes_valid = d.valid[store.node_point(d, j)] != 0;
          const auto own = midpoints || !nodes_valid ? nullptr : own_curve(d, key, store, t);
          return compare(*sl->curve(r, u), d, points_of(d, midpoints), own.get());
        };
        if (task.axis == cf::kTheta) {
          for (std::size_t iu = 0; iu < nu; ++iu)
            for (std::size_t ir = 0; ir < nr; ++ir)
              if (in_sample(sample.ustar, iu) && in_sample(sample.r, ir))
                record((iu * (nt - 1) + task.cell) * nr + ir, check(task.pos, t.ustar[iu], t.r[ir], false));
        } else if (task.axis == cf::kUstar) {
          for (std::size_t ir = 0; ir < nr; ++ir)
            if (in_sample(sample.r, ir))
              record((task.cell * nt + task.it) * nr + ir, check(t.theta_deg[task.it], task.pos, t.r[ir], false));
        } else if (task.axis == cf::kRatio) {
          for (std::size_t iu = 0; iu < nu; ++iu)
            if (in_sample(sample.ustar, iu))
              record((iu * nt + task.it) * (nr - 1) + task.cell,
                     check(t.theta_deg[task.it], t.ustar[iu], task.pos, false));
        } else {
          for (std::size_t iu = 0; iu < nu; ++iu)
            for (std::size_t ir = 0; ir < nr; ++ir) {
              if (!in_sample(sample.ustar, iu) || !in_sample(sample.r, ir)) continue;
              Errors e = check(t.theta_deg[task.it], t.ustar[iu], t.r[ir], true);
              e.worst[cf::kRupture] = e.sum2[cf::kRupture] = 0.0;  // d_rupt exact at the nodes
              record((iu * nt + task.it) * nr + ir, e);
            }
        }
      } catch (const std::exception& e) {
        failure[std::size_t(ti)] = e.what();
      }
    }
    for (const auto& f : failure)
      if (!f.empty()) throw std::runtime_error(f);
    std::array<Errors, cf::kNumAxes> per_axis;
    for (std::size_t ti = 0; ti < tasks.size(); ++ti) {
      const Task& task = tasks[ti];
      per_axis[std::size_t(task.axis)].merge(axis_errors[ti]);
      auto& cells = cert.cells[std::size_t(task.axis)];
      for (const auto& [ci, w] : task_cells[ti])
        for (std::size_t q = 0; q < nq; ++q) cells[ci * nq + q] = std::max(cells[ci * nq + q], w[q]);
      out.failed_checks += failed[ti];
      if (task.axis == cf::kGapAxis) {
        out.gap_ratio = std::max(out.gap_ratio, task_ratio[ti]);
      } else {
        auto& c = out.cells[std::size_t(task.axis)][task.cell];
        c = std::max(c, task_ratio[ti]);
      }
    }
    for (std::size_t a = 0; a < cf::kNumAxes; ++a) {
      cert.worst[a] = per_axis[a].worst;
      cert.points[a] = per_axis[a].points;
      for (std::size_t q = 0; q < nq; ++q)
        cert.rms[a][q] = per_axis[a].points > 0 ? std::sqrt(per_axis[a].sum2[q] / per_axis[a].points) : 0.0;
    }
    cert.present = true;
  } catch (const std::exception& e) {
    out.failure = e.what();
    cert.present = false;
  }
  return out;
}

}  // namespace munsat::tablegen
