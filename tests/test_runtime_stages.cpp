// Stage-level behaviour: isotropic compaction reaches its target (checked by an independent
// Love-Weber sum over the final state), 1 vs 2 threads bitwise identical, resume = uninterrupted.
#include <gtest/gtest.h>
#include <unistd.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/test_files.hpp"
#include "runtime/runner.hpp"
#include "runtime/scene.hpp"
#include "runtime/stage_eta.hpp"

using namespace munsat::runtime;
namespace fs = std::filesystem;

namespace {
using munsat::testing::slurp;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("munsat_test_runtime_stages_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs a scene in directory d (output paths relative to it).
std::unique_ptr<Runner> run_in(const fs::path& d, const std::string& text, const std::vector<std::string>& sets,
                               RunOptions opt) {
  const fs::path old = fs::current_path();
  fs::current_path(d);
  opt.quiet = true;
  auto r = std::make_unique<Runner>(parse_scene(text, "test", sets), opt);
  r->run();
  fs::current_path(old);
  return r;
}

const std::string kCompact = R"([material]
friction_deg = 30.0
[particles]
count = 300
[output]
csv = ""
checkpoint = ""
progress_interval = 0
[[stage]]
type = "generate"
porosity = 0.7
seed = 3
[[stage]]
type = "compact"
p = 20e3
friction_deg = 10.0
unbalanced_tol = 0.01
stress_tol = 0.01
max_steps = 400000
)";

// 1500 spheres so that every OpenMP loop runs in parallel (the engine runs small systems serially).
const std::string kMixed = R"([particles]
count = 1500
[output]
every = 500
checkpoint = "ck.bin"
progress_interval = 0
[[stage]]
type = "generate"
porosity = 0.68
seed = 5
[[stage]]
type = "compact"
p = 20e3
friction_deg = 0.0
max_rate = 2500.0
max_steps = 2500
[[stage]]
type = "strain_path"
R = 0.5
rate = 50.0
target = 0.5
max_steps = 800
)";
}  // namespace

TEST(RuntimeStages, IsotropicCompactionReachesTargetStress) {
  const fs::path d = fresh_dir("compact");
  auto r = run_in(d, kCompact, {}, RunOptions{});
  const Engine& e = r->eng;
  ASSERT_EQ(r->stage_ends().size(), 1u);
  EXPECT_LT(r->stage_ends().back().step, 400000) << "ended by max_steps, not by convergence";
  // independent Love-Weber sum from the final geometry (normal force from the overlap, shear
  // force from the stored contact history)
  Mat3 hand = Mat3::Zero();
  int nc = 0;
  for (std::size_t k = 0; k < e.pairs.size(); ++k) {
    const int i = e.pairs.i[k], j = e.pairs.j[k];
    const Vec3 ds(e.particles().s[0][j] - e.particles().s[0][i] + e.pairs.shift[0][k], e.particles().s[1][j] - e.particles().s[1][i] + e.pairs.shift[1][k],
                  e.particles().s[2][j] - e.particles().s[2][i] + e.pairs.shift[2][k]);
    const Vec3 l = e.H * ds;
    const double ri = e.particles().r[i], rj = e.particles().r[j];
    const double delta = ri + rj - l.norm();
    if (delta <= 0.0) continue;
    ++nc;
    const double kn = 2.0 * 1e8 * ri * rj / (ri + rj);
    const Vec3 f = kn * delta * l.normalized() + Vec3(e.pairs.fs[0][k], e.pairs.fs[1][k], e.pairs.fs[2][k]);
    hand += f * l.transpose();
  }
  hand /= std::abs(e.H.determinant());
  EXPECT_GT(nc, 300);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(hand(k, k), 20e3, 0.01 * 20e3) << "axis " << k;
  double p = 0, q = 0;
  p_q(hand, p, q);
  EXPECT_NEAR(p, 20e3, 0.01 * 20e3);
  EXPECT_LT(e.unbalanced, 0.01);
  EXPECT_LT(r->stage_ends().back().porosity, 0.45);
}

TEST(RuntimeStages, OneTwoAndThreeThreadsGiveBitwiseIdenticalResults) {
  // three threads split the 16 chunks unevenly (runtime/chunk_split.hpp)
  const fs::path d1 = fresh_dir("t1");
  RunOptions o1;
  o1.threads = 1;
  auto a = run_in(d1, kMixed, {}, o1);
  ASSERT_GT(a->eng.pairs.size(), 4000u);
  const std::string ca = slurp(d1 / "timeseries.csv");
  EXPECT_GT(ca.size(), 1000u);
  for (int threads : {2, 3}) {
    const fs::path d2 = fresh_dir(threads == 2 ? "t2" : "t3");
    RunOptions o2;
    o2.threads = threads;
    auto b = run_in(d2, kMixed, {}, o2);
    ASSERT_EQ(a->eng.size(), b->eng.size());
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(0, std::memcmp(a->eng.particles().s[c].data(), b->eng.particles().s[c].data(), a->eng.size() * sizeof(double)));
      EXPECT_EQ(0, std::memcmp(a->eng.particles().v[c].data(), b->eng.particles().v[c].data(), a->eng.size() * sizeof(double)));
      EXPECT_EQ(0, std::memcmp(a->eng.particles().w[c].data(), b->eng.particles().w[c].data(), a->eng.size() * sizeof(double)));
    }
    EXPECT_EQ(ca, slurp(d2 / "timeseries.csv")) << threads << " threads";
    EXPECT_EQ(slurp(d1 / "ck.bin"), slurp(d2 / "ck.bin")) << threads << " threads";
  }
  omp_set_num_threads(2);
}

TEST(RuntimeStages, ResumeEqualsUninterruptedRun) {
  const fs::path full = fresh_dir("full"), part = fresh_dir("part");
  RunOptions o;
  o.threads = 1;  // the thread count is covered by the test above
  auto a = run_in(full, kMixed, {}, o);
  // interrupted in the middle of the servo-controlled compaction, then resumed
  RunOptions os = o;
  os.stop_after = 1777;
  auto b = run_in(part, kMixed, {}, os);
  EXPECT_EQ(b->eng.step, 1777);
  {
    const fs::path old = fs::current_path();
    fs::current_path(part);
    RunOptions orr = o;
    orr.quiet = true;
    auto c = Runner::from_checkpoint("ck.bin", {}, orr);
    c->run();
    fs::current_path(old);
  }
  const std::string ka = slurp(full / "ck.bin"), kc = slurp(part / "ck.bin");
  EXPECT_GT(ka.size(), 10000u);
  EXPECT_EQ(ka, kc) << "final checkpoints differ";
  EXPECT_EQ(slurp(full / "timeseries.csv"), slurp(part / "timeseries.csv"));
}

// The ETA of a stage without a fixed end: exact for a measure that decays geometrically, none
// while it is flat or rising, and none across a change of stage.
TEST(RuntimeStages, ConvergenceEtaIsExactForGeometricDecay) {
  munsat::runtime::ConvergenceEta eta;
  const double k = 1e-3;  // c = 50 exp(-k step): below 1 after log(50)/k steps
  const auto c = [&](std::int64_t step) { return 50.0 * std::exp(-k * static_cast<double>(step)); };
  EXPECT_TRUE(std::isnan(eta.steps_left(1, 0, c(0))));  // no trend yet
  for (std::int64_t step : {500, 1200, 3000}) {
    const double left = eta.steps_left(1, step, c(step));
    EXPECT_NEAR(left, std::log(50.0) / k - static_cast<double>(step), 1e-9 * std::log(50.0) / k) << step;
  }
  EXPECT_EQ(eta.steps_left(1, 5000, c(5000)), 0.0);        // converged: nothing left
  EXPECT_TRUE(std::isnan(eta.steps_left(1, 5100, c(5000))));  // flat
  EXPECT_TRUE(std::isnan(eta.steps_left(1, 5200, 2.0 * c(5000))));  // rising
  EXPECT_TRUE(std::isnan(eta.steps_left(2, 5300, c(100))));  // a new stage starts without a trend
  EXPECT_TRUE(std::isnan(eta.steps_left(2, 5400, std::nan(""))));
}

// A slow run (a large packing): progress lines only a few steps apart, c falling by less than
// 1 % between two of them. The trend is then measured over as many lines as a 1 % fall takes and
// carried on, counted down, in between: exact for a geometric decay once the first 1 % has
// fallen; a measure that stops falling loses its estimate after one trend window.
TEST(RuntimeStages, ConvergenceEtaOfASlowRunSpansSeveralLines) {
  munsat::runtime::ConvergenceEta eta;
  const double k = 1e-4;  // 0.2 % per line of 20 steps
  const auto c = [&](std::int64_t step) { return 50.0 * std::exp(-k * static_cast<double>(step)); };
  const double total = std::log(50.0) / k;
  for (std::int64_t step = 0; step <= 100; step += 20)
    EXPECT_TRUE(std::isnan(eta.steps_left(1, step, c(step)))) << step;  // less than 1 % so far
  for (std::int64_t step = 120; step <= 2000; step += 20) {
    const double left = eta.steps_left(1, step, c(step));
    EXPECT_NEAR(left, total - static_cast<double>(step), 1e-9 * total) << step;
  }
  // flat from step 2000 on: the estimate counts down for one window (120 steps), then none
  const double at = c(2000);
  std::int64_t step = 2000;
  bool gone = false;
  for (int line = 1; line <= 12; ++line) {
    step += 20;
    const double left = eta.steps_left(1, step, at);
    if (std::isnan(left)) { gone = true; break; }
    EXPECT_LE(left, total - 2000.0);
  }
  EXPECT_TRUE(gone);
  EXPECT_LE(step, 2000 + 2 * 120 + 20);
}
