// Lookup API and its documented conventions: rupture, overlap, exactness at the nodes, hyperslab
// slices equal to in-memory ones, out-of-table scenes rejected at load, physical units.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/input_error.hpp"
#include "common/table_lookup.hpp"
#include "common/table_reader.hpp"
#include "tablegen/table_generator.hpp"
#include "tablegen/table_spec.hpp"
#include "tablegen/table_writer.hpp"

using namespace munsat;
namespace ts = munsat::table_schema;
namespace fs = std::filesystem;

namespace {

const std::string kSpec = R"(
[material]
name = "test water"
surface_tension = 0.073
theta_deg = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
[grid]
ustar = { min = 5.0, max = 500.0, count = 7 }
r = { min = 1.0, max = 4.0, count = 6 }
n_gap = 9
)";

const TableData& table() {
  static TableData t = [] {
    tablegen::GenerateOptions opt;
    opt.progress = false;
    opt.certify = false;  // the certificate is tested in test_table_certificate
    tablegen::GenerateSummary sum;
    return tablegen::generate_table(tablegen::parse_table_spec(kSpec, "test"), opt, sum);
  }();
  return t;
}

const std::string& table_file() {
  static std::string p = [] {
    const fs::path d = fs::temp_directory_path() / ("munsat_test_lookup_conv_" + std::to_string(getpid()));
    fs::create_directories(d);
    const std::string f = (d / "t.h5").string();
    tablegen::write_table(table(), f);
    return f;
  }();
  return p;
}

std::shared_ptr<const PairCurve> curve(double theta, double ustar, double r, interp::Method m = interp::Method::kCubic) {
  return TableSlice::from_data(table(), SliceRequest{theta, ustar, ustar, r, r, m})->curve(r, ustar);
}

// Every value of a record with its key (tensors as two entries), in for_each_field's order.
std::vector<std::pair<std::string, double>> fields(const BridgeProperties& b) {
  std::vector<std::pair<std::string, double>> f;
  for_each_field(b, [&](const char* key, const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, AxialTensor>) {
      f.emplace_back(key, v.axial);
      f.emplace_back(key, v.transverse);
    } else {
      f.emplace_back(key, v);
    }
  });
  return f;
}

void expect_input_error(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(LookupConventions, ExactAtTableNodes) {
  const TableData& t = table();
  for (auto m : {interp::Method::kLinear, interp::Method::kCubic})
    for (std::size_t iu : {0u, 3u, 6u})
      for (std::size_t it : {0u, 4u})
        for (std::size_t ir : {0u, 5u}) {
          const auto c = curve(t.theta_deg[it], t.ustar[iu], t.r[ir], m);
          EXPECT_NEAR(c->rupture_gap, t.rupture_gap[t.curve_index(iu, it, ir)], 1e-14);
          for (std::size_t j = 0; j < t.n_gap(); ++j) {
            const std::size_t p = t.point_index(iu, it, ir, j);
            const double g = ts::gap_from_s(t.s[j], c->rupture_gap, c->min_gap);
            EXPECT_NEAR(c->force_star(g), t.bridge[ts::kForce][p], 1e-12 * t.bridge[ts::kForce][p]);
            EXPECT_NEAR(c->volume_star(g), t.bridge[ts::kVolume][p], 1e-11 * t.bridge[ts::kVolume][p]);
            const BridgeProperties b = c->properties(g);
            EXPECT_NEAR(b.delta1_deg, t.bridge[ts::kDelta1][p], 1e-9);
            EXPECT_NEAR(b.area, t.bridge[ts::kArea][p], 1e-11);
            EXPECT_NEAR(b.mu_Gamma.axial, t.bridge[ts::kMuGammaAx][p], 1e-11);
          }
        }
}

TEST(LookupConventions, RuptureOverlapAndGapsBelowContact) {
  const auto c = curve(17.0, 33.0, 1.7);
  const double dr = c->rupture_gap;
  EXPECT_TRUE(c->ruptured(dr));
  EXPECT_TRUE(c->ruptured(1.5 * dr));
  EXPECT_FALSE(c->ruptured(dr * (1 - 1e-9)));
  // Overlap (gap < 0) is evaluated at contact.
  EXPECT_EQ(c->force_star(-0.01), c->force_star(0.0));
  EXPECT_EQ(c->volume_star(-1e-6), c->volume_star(0.0));
  EXPECT_EQ(c->properties(-0.01).gap, 0.0);
  // Beyond rupture the hot-loop call stays finite (the value at rupture); ruptured() is the test.
  EXPECT_TRUE(std::isfinite(c->force_star(2 * dr)));
  EXPECT_EQ(c->force_star(2 * dr), c->force_star(dr));
  // Monotone between: the force grows towards contact for this (small r, moderate u*) case.
  EXPECT_GT(c->force_star(0.0), c->force_star(0.5 * dr));
}

TEST(LookupConventions, PropertiesAreConsistentWithTheHotLoop) {
  const auto c = curve(23.0, 71.0, 2.3);
  const double g = 0.37 * c->rupture_gap;
  const BridgeProperties b = c->properties(g);
  EXPECT_EQ(b.force, c->force_star(g));
  EXPECT_EQ(b.volume, c->volume_star(g));
  EXPECT_EQ(b.mu_Vw.axial, b.volume);
  EXPECT_EQ(b.mu_Vw.transverse, b.volume);
  EXPECT_NEAR(b.gap, g, 1e-15);
  EXPECT_EQ(b.r, 2.3);
  EXPECT_EQ(b.ustar, 71.0);
  EXPECT_EQ(b.theta_deg, 23.0);
  EXPECT_EQ(b.rupture_gap, c->rupture_gap);
  double f, v;
  c->force_volume_star(g, f, v);
  EXPECT_EQ(f, b.force);
  EXPECT_EQ(v, b.volume);
}

TEST(LookupConventions, PreparedCurveGivesBitwiseTheSameRecord) {
  // PreparedPairCurve collapses every s node once; its record must be PairCurve::properties'
  // bit for bit: at the s nodes, between them, in overlap, below d_min and beyond rupture.
  for (auto m : {interp::Method::kLinear, interp::Method::kCubic})
    for (const auto& [theta, ustar, r] : {std::tuple{23.0, 71.0, 2.3}, std::tuple{0.0, 5.0, 1.0}, std::tuple{60.0, 500.0, 4.0}}) {
      const auto c = curve(theta, ustar, r, m);
      const PreparedPairCurve prepared(c);
      std::vector<double> gaps{-0.01, 0.0, c->min_gap, c->rupture_gap, 1.5 * c->rupture_gap};
      for (double s : table().s) gaps.push_back(ts::gap_from_s(s, c->rupture_gap, c->min_gap));
      for (int k = 1; k < 200; ++k) gaps.push_back(c->rupture_gap * k / 200.0);
      for (double g : gaps) {
        const auto fa = fields(c->properties(g)), fb = fields(prepared.properties(g));
        ASSERT_EQ(fa.size(), fb.size());
        for (std::size_t i = 0; i < fa.size(); ++i) {
          EXPECT_TRUE(std::isfinite(fa[i].second)) << fa[i].first << " at gap " << g;
          EXPECT_EQ(fa[i].second, fb[i].second) << fa[i].first << " at gap " << g << " (" << interp::method_name(m) << ")";
        }
      }
    }
}

TEST(LookupConventions, FileSliceEqualsInMemorySlice) {
  const SliceRequest req{27.0, 9.0, 300.0, 1.2, 3.5, interp::Method::kCubic};
  const auto a = TableSlice::load(table_file(), req);
  const auto b = TableSlice::from_data(table(), req);
  EXPECT_LT(a->ustar().size(), table().n_u() + 1);
  for (double u : {9.0, 40.0, 300.0})
    for (double r : {1.2, 2.0, 3.5}) {
      const auto ca = a->curve(r, u), cb = b->curve(r, u);
      EXPECT_EQ(ca->rupture_gap, cb->rupture_gap);
      for (double x : {0.0, 0.3, 0.99}) EXPECT_EQ(ca->force_star(x * ca->rupture_gap), cb->force_star(x * cb->rupture_gap));
    }
}

TEST(LookupConventions, OutOfTableScenesFailAtLoadNamingTheSpecRange) {
  expect_input_error([] { TableSlice::load(table_file(), SliceRequest{65.0, 10, 10, 1, 1}); }, "material.theta_deg");
  expect_input_error([] { TableSlice::load(table_file(), SliceRequest{10.0, 1.0, 10, 1, 1}); }, "grid.ustar");
  expect_input_error([] { TableSlice::load(table_file(), SliceRequest{10.0, 10, 900.0, 1, 1}); }, "grid.ustar");
  expect_input_error([] { TableSlice::load(table_file(), SliceRequest{10.0, 10, 10, 1, 5.0}); }, "grid.r");
  const auto s = TableSlice::from_data(table(), SliceRequest{10.0, 10, 20, 1, 2});
  expect_input_error([&] { s->curve(3.0, 15.0); }, "r range");
  expect_input_error([&] { s->curve(1.5, 25.0); }, "u* range");
  expect_input_error([] { interp::parse_method("quadratic"); }, "linear, cubic");
}

// Glass beads of radius 0.2..0.6 mm in water (theta 12.5 deg) at u_c = 2 kPa.
static SceneLookup::Scene glass_beads_scene() {
  SceneLookup::Scene sc;
  sc.surface_tension = 0.073;
  sc.theta_deg = 12.5;
  sc.capillary_pressure = 2000.0;
  sc.radius_min = 0.2e-3;
  sc.radius_max = 0.6e-3;
  return sc;
}

TEST(LookupConventions, SceneInPhysicalUnits) {
  // Glass beads of radius 0.2..0.6 mm at u_c = 2 kPa: u* = u_c R2/gamma in [5.5, 16.4], r in [1, 3].
  const SceneLookup::Scene sc = glass_beads_scene();
  SceneLookup scene(table_file(), sc);
  const PairBridge p = scene.pair(0.3e-3, 0.5e-3), q = scene.pair(0.5e-3, 0.3e-3);
  EXPECT_EQ(&p.curve(), &q.curve());  // cached pair class, symmetric in the radii
  const double r2 = 0.5e-3, ustar = 2000.0 * r2 / 0.073;
  const auto c = curve(12.5, ustar, 5.0 / 3.0);
  EXPECT_NEAR(p.rupture_gap_m(), c->rupture_gap * r2, 1e-15);
  const double gap_m = 0.4 * p.rupture_gap_m();
  EXPECT_NEAR(p.force_newton(gap_m), 2 * std::numbers::pi * 0.073 * r2 * c->force_star(gap_m / r2), 1e-15);
  double fn, vm;
  p.force_volume(gap_m, fn, vm);
  EXPECT_NEAR(vm, c->volume_star(gap_m / r2) * r2 * r2 * r2, 1e-24);
  EXPECT_FALSE(p.ruptured(gap_m));
  EXPECT_TRUE(p.ruptured(p.rupture_gap_m()));
  // A drying path: u_c rises, the slice is rebuilt; outside the table it fails at load.
  scene.set_capillary_pressure(4000.0);
  EXPECT_NEAR(scene.slice().request().ustar_max, 4000.0 * 0.6e-3 / 0.073, 1e-9);
  const PairBridge p2 = scene.pair(0.3e-3, 0.5e-3);
  EXPECT_LT(p2.rupture_gap_m(), p.rupture_gap_m());  // higher suction, smaller bridge
  expect_input_error([&] { scene.set_capillary_pressure(1e5); }, "grid.ustar");
  expect_input_error([&] { SceneLookup s2(table_file(), [&] { auto x = sc; x.radius_max = 1.0e-3; return x; }()); }, "grid.r");
  expect_input_error([&] { scene.pair(0.1e-3, 0.3e-3); }, "radius range");
}

TEST(LookupConventions, PairCacheStaysBoundedWithUniqueRadii) {
  // A polydisperse run forms bridges with ever new radius pairs; curves no bridge holds any more
  // must leave the cache (its size was the count of all pairs ever formed), while the curves of
  // live bridges stay shared.
  const SceneLookup::Scene sc = glass_beads_scene();
  SceneLookup scene(table_file(), sc);
  std::vector<PairBridge> live;
  const int n = 5 * static_cast<int>(SceneLookup::kCacheSweepStart);
  for (int k = 0; k < n; ++k) {
    const double ra = 0.3e-3 + 0.2e-3 * k / n, rb = 0.35e-3;  // a new pair every time
    PairBridge b = scene.pair(ra, rb);
    if (k % 10 == 0) live.push_back(std::move(b));  // one bridge in ten stays
  }
  const std::size_t held = live.size();
  EXPECT_LE(scene.cached_curves(), 2 * held + SceneLookup::kCacheSweepStart);
  EXPECT_GE(scene.cached_curves(), held);
  // a live bridge's pair still finds its own curve in the cache
  const double ra0 = 0.3e-3, rb0 = 0.35e-3;
  EXPECT_EQ(&scene.pair(ra0, rb0).curve(), &live.front().curve());
}

TEST(LookupConventions, CurvesEndingAboveContactClampToTheirLastGap) {
  // No curve of the solver ends above contact (the family extends the filling angles), so the
  // d_min > 0 path is exercised on a synthetic copy: same values, min_gap moved to 0.2 d_rupt.
  TableData t = table();
  for (std::size_t c = 0; c < t.n_curves(); ++c) {
    t.min_gap[c] = 0.2 * t.rupture_gap[c];
    t.status[c] = int(ts::CurveStatus::kEndsAboveContact);
  }
  const auto c = TableSlice::from_data(t, SliceRequest{t.theta_deg[2], t.ustar[3], t.ustar[3], t.r[1], t.r[1]})
                     ->curve(t.r[1], t.ustar[3]);
  EXPECT_NEAR(c->min_gap, 0.2 * c->rupture_gap, 1e-15);
  const double last = t.bridge[ts::kForce][t.point_index(3, 2, 1, t.n_gap() - 1)];
  EXPECT_NEAR(c->force_star(c->min_gap), last, 1e-12 * last);
  EXPECT_EQ(c->force_star(0.5 * c->min_gap), c->force_star(c->min_gap));
  EXPECT_EQ(c->force_star(-1.0), c->force_star(c->min_gap));
  EXPECT_NEAR(c->properties(0.0).gap, c->min_gap, 1e-15);
  EXPECT_FALSE(c->ruptured(0.0));
}
