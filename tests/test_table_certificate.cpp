// Table certificates and adaptive grids: the certified error holds at random points the table
// was not built from (direct solves with a fixed seed), an adaptive grid reaches its tolerance
// with more nodes than it started from, the certificate survives the file, and bad adapt keys
// are refused naming the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>

#include "common/input_error.hpp"
#include "common/table_lookup.hpp"
#include "common/table_reader.hpp"
#include "tablegen/bridge_family.hpp"
#include "tablegen/table_certify.hpp"
#include "tablegen/table_generator.hpp"
#include "tablegen/table_spec.hpp"
#include "tablegen/table_writer.hpp"

namespace fs = std::filesystem;
namespace cf = munsat::certificate;
using munsat::TableCertificate;
using munsat::TableData;

namespace {

const std::string kDomain = R"(
[material]
name = "test water"
surface_tension = 0.073
theta_deg = { min = 10.0, max = 40.0, count = COUNT_T }
[grid]
ustar = { min = 5.0, max = 200.0, count = COUNT_U }
r = { min = 1.0, max = 3.0, count = COUNT_R }
n_gap = 9
)";

std::string spec_text(int nt, int nu, int nr, const std::string& extra = "") {
  std::string s = kDomain;
  s.replace(s.find("COUNT_T"), 7, std::to_string(nt));
  s.replace(s.find("COUNT_U"), 7, std::to_string(nu));
  s.replace(s.find("COUNT_R"), 7, std::to_string(nr));
  return s + extra;
}

TableData generate(const std::string& text, munsat::tablegen::GenerateSummary* out = nullptr) {
  munsat::tablegen::GenerateOptions opt;
  opt.progress = false;
  opt.threads = 2;
  munsat::tablegen::GenerateSummary sum;
  TableData t = munsat::tablegen::generate_table(munsat::tablegen::parse_table_spec(text, "test"), opt, sum);
  if (out) *out = sum;
  return t;
}

// Worst error per certified quantity over random points of the table's domain (fixed seed, not
// used by the generator), as the certificate measures it.
TableCertificate::PerQuantity random_errors(const TableData& t, int points, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  TableCertificate::PerQuantity worst{};
  for (int i = 0; i < points; ++i) {
    const double th = t.theta_deg.front() + (t.theta_deg.back() - t.theta_deg.front()) * U(rng);
    const double u = t.ustar.front() * std::pow(t.ustar.back() / t.ustar.front(), U(rng));
    const double r = t.r.front() * std::pow(t.r.back() / t.r.front(), U(rng));
    const double a = U(rng), b = U(rng);
    munsat::tablegen::BridgeFamily fam({r, th, u}, munsat::tablegen::SolverAccuracy{t.meta.rel_tol});
    const double dr = fam.rupture_gap(), dm = fam.min_gap();
    // a third in the last 0.1 % before rupture (down to 1e-5 of d_rupt), the rest uniform in s
    const double g = a < 1.0 / 3.0 ? dr * (1.0 - (1e-5 + (1e-3 - 1e-5) * b)) : dr - (dr - dm) * b * b;
    const auto d = fam.stable_at_gap(g);
    if (!d) continue;
    munsat::SliceRequest req{th, u, u, r, r, munsat::interp::Method::kCubic};
    const auto c = munsat::TableSlice::from_data(t, req)->curve(r, u);
    const munsat::BridgeProperties l = c->properties(g);
    auto rel = [](double x, double y) { return std::abs(x - y) / std::abs(y); };
    const double scale = 2.0 * std::numbers::pi * d->force * (1.0 / r + 1.0 + g);
    const TableCertificate::PerQuantity e{rel(l.force, d->force), rel(l.volume, d->volume), rel(c->rupture_gap, dr),
                                          rel(l.mu_Ssw.axial, d->mu_Ssw.axial), rel(l.mu_Ssw.transverse, d->mu_Ssw.transverse),
                                          rel(l.mu_Saw.axial, d->mu_Saw.axial), rel(l.mu_Saw.transverse, d->mu_Saw.transverse),
                                          std::abs(l.mu_Gamma.axial - d->mu_Gamma.axial) / scale,
                                          std::abs(l.mu_Gamma.transverse - d->mu_Gamma.transverse) / scale};
    for (std::size_t q = 0; q < cf::kNumQuantities; ++q) worst[q] = std::max(worst[q], e[q]);
  }
  return worst;
}

fs::path temp_dir() {
  static const fs::path d = fs::temp_directory_path() / ("munsat_test_certificate_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(TableCertificate, FixedGridCertificateHoldsAtRandomPoints) {
  const TableData t = generate(spec_text(4, 5, 3));
  ASSERT_TRUE(t.cert.present);
  const auto bound = t.cert.bound();
  for (std::size_t a = 0; a < cf::kNumAxes; ++a) {
    EXPECT_GT(t.cert.points[a], 0) << cf::kAxisNames[a];
    EXPECT_GT(t.cert.worst[a][cf::kForce], 0) << cf::kAxisNames[a];  // every axis interpolates
    EXPECT_LE(t.cert.rms[a][cf::kForce], t.cert.worst[a][cf::kForce]);
  }
  EXPECT_EQ(t.cert.worst[cf::kGapAxis][cf::kRupture], 0.0);  // d_rupt is exact on the nodes
  const auto seen = random_errors(t, 60, 20260);
  for (std::size_t q = 0; q < cf::kNumQuantities; ++q) {
    EXPECT_GT(bound[q], 0) << cf::kQuantityNames[q];
    EXPECT_LE(seen[q], 2.0 * bound[q]) << cf::kQuantityNames[q] << ": seen " << seen[q] << ", certified " << bound[q];
  }
}

TEST(TableCertificate, AdaptiveGridReachesItsTolerance) {
  const std::string domain = R"(
[material]
name = "test water"
surface_tension = 0.073
theta_deg = [10.0, 30.0]
[grid]
ustar = [10.0, 100.0]
r = [1.0, 2.0]
n_gap = 7
[adapt]
tolerance = 2e-3
quantities = ["force", "rupture_gap"]
)";
  munsat::tablegen::GenerateSummary sum;
  const TableData t = generate(domain, &sum);
  ASSERT_TRUE(t.cert.present);
  EXPECT_TRUE(t.cert.converged);
  EXPECT_GT(sum.rounds, 1);
  EXPECT_GT(t.n_curves(), 8u);  // nodes were inserted
  const auto bound = t.cert.bound();
  for (int q : {cf::kForce, cf::kRupture}) EXPECT_LE(bound[std::size_t(q)], 2e-3) << cf::kQuantityNames[std::size_t(q)];
  const auto seen = random_errors(t, 40, 20261);
  for (int q : {cf::kForce, cf::kRupture})
    EXPECT_LE(seen[std::size_t(q)], 2.0 * bound[std::size_t(q)]) << cf::kQuantityNames[std::size_t(q)];
}

TEST(TableCertificate, SurvivesTheFileAndLocalisesToSlices) {
  const TableData t = generate(spec_text(3, 4, 2));
  const std::string path = (temp_dir() / "cert.h5").string();
  munsat::tablegen::write_table(t, path);
  const TableData back = munsat::read_table(path);
  ASSERT_TRUE(back.cert.present);
  for (std::size_t a = 0; a < cf::kNumAxes; ++a) {
    EXPECT_EQ(back.cert.cells[a], t.cert.cells[a]);
    for (std::size_t q = 0; q < cf::kNumQuantities; ++q) {
      EXPECT_EQ(back.cert.worst[a][q], t.cert.worst[a][q]);
      EXPECT_EQ(back.cert.rms[a][q], t.cert.rms[a][q]);
    }
  }
  // A slice at a theta node reads one theta column: no theta cell in its box.
  munsat::SliceRequest at_node{t.theta_deg[1], 10.0, 20.0, 1.2, 1.5, munsat::interp::Method::kCubic};
  munsat::SliceRequest between{0.5 * (t.theta_deg[0] + t.theta_deg[1]), 10.0, 20.0, 1.2, 1.5, munsat::interp::Method::kCubic};
  const auto s1 = munsat::TableSlice::load(path, at_node), s2 = munsat::TableSlice::load(path, between);
  ASSERT_TRUE(s1->certified() && s2->certified());
  const auto whole = t.cert.bound();
  for (std::size_t q = 0; q < cf::kNumQuantities; ++q) {
    EXPECT_LE(s1->certified_error()[q], whole[q] * (1 + 1e-15));
    EXPECT_LE(s2->certified_error()[q], whole[q] * (1 + 1e-15));
    EXPECT_LE(s1->certified_error()[q], s2->certified_error()[q]);
  }
  // Without the certificate the file still reads; the slice says so.
  munsat::tablegen::GenerateOptions opt;
  opt.progress = false;
  opt.certify = false;
  munsat::tablegen::GenerateSummary sum;
  const TableData bare = munsat::tablegen::generate_table(munsat::tablegen::parse_table_spec(spec_text(2, 2, 2), "t"), opt, sum);
  EXPECT_FALSE(bare.cert.present);
  const std::string bare_path = (temp_dir() / "bare.h5").string();
  munsat::tablegen::write_table(bare, bare_path);
  EXPECT_FALSE(munsat::TableSlice::load(bare_path, at_node)->certified());
}

TEST(TableCertificate, BadAdaptKeysNameTheKey) {
  auto expect_error = [](const std::string& extra, const std::string& key) {
    try {
      munsat::tablegen::parse_table_spec(spec_text(2, 2, 2, extra), "t");
      FAIL() << "accepted: " << extra;
    } catch (const munsat::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expect_error("[adapt]\ntolerance = 2.0\n", "adapt.tolerance");
  expect_error("[adapt]\ntolerance = 0.0\n", "adapt.tolerance");
  expect_error("[adapt]\nquantities = [\"force\"]\n", "adapt.tolerance");
  expect_error("[adapt]\ntolerance = 1e-4\nquantities = [\"forse\"]\n", "adapt.quantities[0]");
  expect_error("[adapt]\ntolerance = 1e-4\nmax_curves = 0\n", "adapt.max_curves");
  expect_error("[adapt]\ntolerance = 1e-4\nrefine = true\n", "adapt.refine");
}

// The certified error is the worst grid box's sum of its axes' errors at the box's corners, not
// the sum of the axes' worst anywhere: two end cells of different axes that no box shares.
TEST(TableCertificate, BoundIsTheWorstBoxNotTheSumOfAxisWorsts) {
  TableCertificate c;
  const std::size_t nu = 3, nt = 3, nr = 2, nq = cf::kNumQuantities;
  c.grid_shape = {nu, nt, nr};
  const auto sizes = TableCertificate::cell_shape_size(nu, nt, nr);
  for (std::size_t a = 0; a < cf::kNumAxes; ++a) c.cells[a].assign(sizes[a], 0.0);
  auto set = [&](int axis, std::size_t iu, std::size_t it, std::size_t ir, double e) {
    const std::size_t ct = nt - (axis == cf::kTheta ? 1 : 0), cr = nr - (axis == cf::kRatio ? 1 : 0);
    c.cells[std::size_t(axis)][((iu * ct + it) * cr + ir) * nq + cf::kForce] = e;
  };
  // theta cell 1 (between theta nodes 1 and 2) at u* node 2, r node 0: 4e-3 (a box with u* cell 1).
  set(cf::kTheta, 2, 1, 0, 4e-3);
  // u* cell 0 at theta node 0, r node 1: 3e-3 (boxes with theta cell 0 only).
  set(cf::kUstar, 0, 0, 1, 3e-3);
  // r cell 0 everywhere 1e-4; the gap axis 2e-4 at the curve (u* 1, theta 1, r 1), 1e-5 elsewhere.
  for (std::size_t iu = 0; iu < nu; ++iu)
    for (std::size_t it = 0; it < nt; ++it) {
      set(cf::kRatio, iu, it, 0, 1e-4);
      for (std::size_t ir = 0; ir < nr; ++ir) set(cf::kGapAxis, iu, it, ir, 1e-5);
    }
  set(cf::kGapAxis, 1, 1, 1, 2e-4);
  for (std::size_t a = 0; a < cf::kNumAxes; ++a)
    for (std::size_t i = 0; i < c.cells[a].size(); i += nq) c.worst[a][cf::kForce] = std::max(c.worst[a][cf::kForce], c.cells[a][i]);
  // Box (u* cell 1, theta cell 1, r cell 0): 4e-3 + 0 (u* cell 1) + 1e-4 + 2e-4 (corner (1, 1, 1)).
  // Box (u* cell 0, theta cell 0, r cell 0): 0 + 3e-3 + 1e-4 + 2e-4 (corner (1, 1, 1)).
  EXPECT_DOUBLE_EQ(c.bound()[cf::kForce], 4e-3 + 1e-4 + 2e-4);
  EXPECT_DOUBLE_EQ(c.axis_sum()[cf::kForce], 4e-3 + 3e-3 + 1e-4 + 2e-4);
  // A node box on u* node 0 only (theta 0..1, r 0..1): u* has no cell there; the theta cell 0 at
  // u* node 0 is 0, so its bound is r's 1e-4 plus the gap's 1e-5.
  EXPECT_DOUBLE_EQ(c.bound_in(nu, nt, nr, 0, 1, 0, 2, 0, 2)[cf::kForce], 1e-4 + 1e-5);
  // The node box of u* 0..1, theta 0..1, r 0..1: the u* cell 0 (3e-3 at theta 0, r 1), r 1e-4, gap 2e-4.
  EXPECT_DOUBLE_EQ(c.bound_in(nu, nt, nr, 0, 2, 0, 2, 0, 2)[cf::kForce], 3e-3 + 1e-4 + 2e-4);
}

// An adaptive round's estimate compares the checks on every other node of the other axes: a subset
// of the certificate's points, so each of its cells and its bound are at most the certificate's
// (exact, cell by cell), from a quarter or so of the check curves.
TEST(TableCertificate, EstimateOnEveryOtherNodeNeverExceedsTheCertificate) {
  namespace tg = munsat::tablegen;
  const tg::Grid g{{10.0, 20.0, 30.0, 40.0, 50.0}, {5.0, 12.0, 30.0, 80.0, 200.0}, {1.0, 1.6, 3.0}};
  tg::CurveStore store(1e-10, 9);
  std::vector<tg::CurveKey> nodes;
  for (double th : g.theta_deg)
    for (double u : g.ustar)
      for (double r : g.r) nodes.push_back({th, u, r});
  store.solve(nodes, tg::CurveStore::Kind::kNode, {});
  munsat::TableMetadata meta;
  meta.surface_tension = 0.073;
  meta.rel_tol = 1e-10;
  std::vector<std::string> problems;
  const TableData t = tg::assemble_table(g, store, meta, problems);
  ASSERT_TRUE(problems.empty());
  const tg::GridSample sample = tg::every_other(g);
  const auto some = tg::check_keys(g, sample), all = tg::check_keys(g);
  EXPECT_LT(double(some.size()), 0.6 * double(all.size()));
  store.solve(all, tg::CurveStore::Kind::kCheck, {});
  TableCertificate::PerQuantity weight{};
  weight[cf::kForce] = 1.0;
  const tg::Certification full = tg::certify(t, g, store, weight), est = tg::certify(t, g, store, weight, sample);
  ASSERT_TRUE(full.cert.present && est.cert.present);
  std::size_t cells_below = 0;
  for (std::size_t a = 0; a < cf::kNumAxes; ++a) {
    ASSERT_EQ(est.cert.cells[a].size(), full.cert.cells[a].size());
    for (std::size_t i = 0; i < full.cert.cells[a].size(); ++i) {
      EXPECT_LE(est.cert.cells[a][i], full.cert.cells[a][i]) << cf::kAxisNames[a] << " " << i;
      cells_below += est.cert.cells[a][i] < full.cert.cells[a][i];
    }
  }
  EXPECT_GT(cells_below, 0u);  // the estimate skips nodes
  for (std::size_t q = 0; q < cf::kNumQuantities; ++q) EXPECT_LE(est.cert.bound()[q], full.cert.bound()[q]);
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t i = 0; i < full.cells[a].size(); ++i) EXPECT_LE(est.cells[a][i], full.cells[a][i]);
  EXPECT_GT(full.cert.bound()[cf::kForce], 0.0);
}
