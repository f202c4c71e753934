#pragma once
// The interpolation error a table leaves (common/table_certificate.hpp), measured against direct
// solves, and what an adaptive grid refines.
//
// Every curve, of the table or of a check, is solved once into a CurveStore keyed by its exact
// (theta, u*, r): at s = k / (2 (n_gap - 1)), k = 0 .. 2 (n_gap - 1) (the table's s nodes at even
// k, the midpoints of its s cells at odd k) and at the near-fold gaps d_rupt (1 - rho),
// rho in certificate::kFoldBand. The midpoints of a table curve give its gap-axis check. An
// adaptive round moves the nodes, so each round has a store of its own.
//
// Check positions along theta, log u*, log r: the midpoint of each cell and, where it lies more
// than a tenth of the cell away, the point of the cell where the error factor
// |prod_k (x - x_k)| of its 6-point Lagrange stencil is largest (the end cells). On these axes
// the near-fold points are compared with the check curve's own s-interpolation, so that each
// axis' cell error is its own (the gap axis measures the s-interpolation's).
#include <array>
#include <compare>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/table_data.hpp"
#include "tablegen/table_generator.hpp"

namespace munsat::tablegen {

struct CurveKey {
  double theta_deg, ustar, r;
  auto operator<=>(const CurveKey&) const = default;
};

struct Grid {
  std::vector<double> theta_deg, ustar, r;
  std::size_t curves() const { return theta_deg.size() * ustar.size() * r.size(); }
};

class CurveStore {
 public:
  // with_checks: node curves also get the s midpoints and the near-fold points (what certify()
  // compares); without, the table's s nodes only.
  CurveStore(double rel_tol, std::size_t n_gap, bool with_checks = true);
  std::size_t n_gap() const { return n_gap_; }
  double rel_tol() const { return rel_tol_; }
  bool with_checks() const { return with_checks_; }
  enum class Kind { kNode, kCheck };  // a check curve: the table's s nodes and the near-fold points
  // Solves every key not stored yet (a node key stored as a check curve is solved again with its
  // midpoints). OpenMP, dynamic schedule; each curve into its own slot, so the result does not
  // depend on the thread count. progress(done, total) from one thread.
  void solve(const std::vector<CurveKey>& keys, Kind kind, const std::function<void(std::size_t, std::size_t)>& progress);
  const CurveSolution& at(const CurveKey& k) const;  // std::out_of_range if not solved
  // Point index of the table's s node j in a stored curve.
  std::size_t node_point(const CurveSolution& c, std::size_t j) const { return j * ((c.n_s - 1) / (n_gap_ - 1)); }
  std::size_t size() const { return map_.size(); }
  std::size_t solves() const { return solves_; }

 private:
  double rel_tol_;
  std::size_t n_gap_;
  std::vector<double> s_nodes_, s_ext_;
  bool with_checks_;
  struct Entry {
    std::unique_ptr<const CurveSolution> curve;
    bool midpoints;
  };
  std::map<CurveKey, Entry> map_;
  std::size_t solves_ = 0;
};

// The table of a grid from the store's curves (every node curve must be stored); axes, s and
// curve arrays set, meta copied. problems: the curves that failed.
TableData assemble_table(const Grid& g, const CurveStore& store, const TableMetadata& meta,
                         std::vector<std::string>& problems);

// Which nodes of each axis the checks of the other axes use: every node (a certificate), or a
// subset (an estimate of an adaptive round, every_other()). Empty: every node.
struct GridSample {
  std::vector<char> theta, ustar, r;
  // Whether node i of an axis with this pick list is used (an empty list uses every node).
  static bool picked(const std::vector<char>& pick, std::size_t i) { return pick.empty() || pick[i] != 0; }
  // Whether some node of some axis is left out (an empty sample leaves none out).
  bool skips_nodes() const {
    for (const auto* axis : {&theta, &ustar, &r})
      for (char picked : *axis)
        if (!picked) return true;
    return false;
  }
};
// Every other node of each axis and its last one.
GridSample every_other(const Grid& g);

// The check curves a grid's certificate needs (every axis, every node of the other axes), or those
// of an estimate on the nodes of `sample`.
std::vector<CurveKey> check_keys(const Grid& g, const GridSample& sample = {});

struct Certification {
  TableCertificate cert;
  // Per axis theta, u*, r, per cell: the largest error over the refined quantities and the nodes
  // of the other axes divided by the axis' share of the tolerance.
  std::array<std::vector<double>, 3> cells;
  double gap_ratio = 0.0;  // the same for the gap axis (worst over every curve)
  std::size_t failed_checks = 0;
  std::string failure;  // non-empty when the table could not be certified (e.g. a failed curve)
};

// Compares the lookup of `t` (the "cubic" scheme) with the store's check curves. `weight[q]`:
// 1 / target of quantity q on one axis (0: not refined on), see table_generator.cpp. With a
// sample that is not full, only the checks on its nodes are compared: an estimate whose errors
// are at most the certificate's (the cells off the sample are 0), never stored as one.
Certification certify(const TableData& t, const Grid& g, const CurveStore& store,
                      const TableCertificate::PerQuantity& weight, const GridSample& sample = {});

}  // namespace munsat::tablegen
