// The geometric starts of a generate stage (runtime/packing.hpp): random insertion and the quenched
// packing leave no overlapping pair (checked by an all-pairs search at the nearest periodic
// image), the quenched packing has the requested porosity and is the same for any thread count, and
// the scene keys of a generate stage reject bad values naming key, value and range.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <string>

#include "common/input_error.hpp"
#include "runtime/packing.hpp"
#include "runtime/runner.hpp"
#include "runtime/scene.hpp"

using namespace munsat::runtime;

namespace {
constexpr double kPi = 3.14159265358979323846;

std::vector<double> radii(std::size_t n, double rmin, double rmax, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::vector<double> r(n);
  for (auto& x : r) x = rmin + (rmax - rmin) * uniform01(g);
  return r;
}

double cell_for(const std::vector<double>& r, double porosity) {
  double vs = 0.0;
  for (double x : r) vs += 4.0 / 3.0 * kPi * x * x * x;
  return std::cbrt(vs / (1.0 - porosity));
}

// The smallest (d - r_i - r_j) / (r_i + r_j) over every pair, at the nearest periodic image.
double smallest_gap(const std::vector<Vec3>& x, const std::vector<double>& r, double L) {
  double g = 1e300;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      Vec3 d = x[j] - x[i];
      for (int c = 0; c < 3; ++c) d[c] -= L * std::round(d[c] / L);
      g = std::min(g, (d.norm() - r[i] - r[j]) / (r[i] + r[j]));
    }
  return g;
}

void expect_in_cell(const std::vector<Vec3>& x, double L) {
  for (const Vec3& p : x)
    for (int c = 0; c < 3; ++c) {
      EXPECT_GE(p[c], 0.0);
      EXPECT_LT(p[c], L);
    }
}
}  // namespace

TEST(Packing, RandomInsertionLeavesNoOverlap) {
  const auto r = radii(3000, 10e-6, 14e-6, 7);
  const double L = cell_for(r, 0.72);
  std::mt19937_64 g(3);
  std::vector<Vec3> x;
  std::size_t last_tick = 0;
  ASSERT_TRUE(insert_random(r, L, g, 200000, x, [&](std::size_t k) { last_tick = k; }));
  ASSERT_EQ(x.size(), r.size());
  EXPECT_EQ(last_tick, r.size());
  expect_in_cell(x, L);
  EXPECT_GE(smallest_gap(x, r, L), 0.0);
}

TEST(Packing, RandomInsertionReportsATooDenseCell) {
  const auto r = radii(500, 10e-6, 10e-6, 1);
  std::mt19937_64 g(1);
  std::vector<Vec3> x;
  EXPECT_FALSE(insert_random(r, cell_for(r, 0.45), g, 2000, x, [](std::size_t) {}));
}

// 6000 spheres: the relaxation's loops run in parallel (more than 4000 spheres).
TEST(Packing, QuenchedPackingHasNoOverlapAndIsTheSameForAnyThreadCount) {
  const auto r = radii(6000, 7.5e-6, 22.5e-6, 5);  // radius ratio 3
  const double L = cell_for(r, 0.46);
  std::vector<QuenchResult> runs;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    std::mt19937_64 g(11);
    std::int64_t ticks = 0;
    runs.push_back(quench_packing(r, L, g, kQuenchMaxIterations, [&](std::int64_t, double c) {
      EXPECT_TRUE(std::isfinite(c));
      ++ticks;
    }));
    EXPECT_GT(ticks, 0);
  }
  omp_set_num_threads(2);
  const QuenchResult& a = runs[0];
  ASSERT_TRUE(a.converged);
  ASSERT_EQ(a.x.size(), r.size());
  expect_in_cell(a.x, L);
  EXPECT_GT(smallest_gap(a.x, a.r, L), 0.0);
  EXPECT_LT(a.max_overlap, 0.0);
  // the same radii (the relaxation reorders the spheres), so the same solid volume and porosity
  double v0 = 0, v1 = 0;
  for (double x : r) v0 += x * x * x;
  for (double x : a.r) v1 += x * x * x;
  EXPECT_NEAR(v1, v0, 1e-12 * v0);
  for (std::size_t t = 1; t < runs.size(); ++t) {
    ASSERT_EQ(runs[t].x.size(), a.x.size());
    EXPECT_EQ(runs[t].iterations, a.iterations);
    bool same = true;
    for (std::size_t k = 0; k < a.x.size(); ++k) same = same && runs[t].x[k] == a.x[k] && runs[t].r[k] == a.r[k];
    EXPECT_TRUE(same) << t + 1 << " threads";
  }
}

TEST(Packing, QuenchStageGivesTheRequestedPorosity) {
  const std::string scene = R"([particles]
count = 800
[output]
csv = ""
checkpoint = ""
progress_interval = 0
[[stage]]
type = "generate"
method = "quench"
porosity = 0.41
seed = 2
)";
  RunOptions o;
  o.quiet = true;
  Runner run(parse_scene(scene, "test", {}), o);
  run.run();
  EXPECT_EQ(run.eng.size(), 800u);
  EXPECT_NEAR(run.eng.porosity(), 0.41, 1e-12);
}

TEST(Packing, GenerateKeysRejectBadValues) {
  const std::string base = "[[stage]]\ntype = \"generate\"\n";
  const auto message = [&](const std::vector<std::string>& sets) {
    try {
      parse_scene(base, "test", sets);
    } catch (const munsat::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string m = message({"stage.0.method=\"shake\""});
  EXPECT_NE(m.find("stage.0.method"), std::string::npos) << m;
  EXPECT_NE(m.find("shake"), std::string::npos) << m;
  EXPECT_NE(m.find("\"quench\""), std::string::npos) << m;
  m = message({"stage.0.method=\"quench\"", "stage.0.porosity=0.3"});
  EXPECT_NE(m.find("stage.0.porosity"), std::string::npos) << m;
  EXPECT_NE(m.find("0.3"), std::string::npos) << m;
  EXPECT_NE(m.find("method quench"), std::string::npos) << m;
  m = message({"stage.0.porosity=0.39"});  // insert (the default) stops at 0.4
  EXPECT_NE(m.find("stage.0.porosity"), std::string::npos) << m;
  EXPECT_NE(m.find("[0.4, 1)"), std::string::npos) << m;
  EXPECT_TRUE(message({"stage.0.method=\"quench\"", "stage.0.porosity=0.39"}).empty());
}
