// A random wet packing: Eq. 4 = Eq. 5 within a bound derived from the lookup's
// deviation from the direct solve, S_r against a hand sum of directly solved bridge volumes, the
// kernel's capillary stress against the measurement, the total-stress servo, a change of u_c
// breaking exactly the bridges beyond the new rupture distance (and forming none at a distance),
// resume equal to an uninterrupted wet run, tests branched from one preparation equal to separate
// runs, a dry scene loading no table, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <omp.h>
#include <unistd.h>

#include "common/input_error.hpp"
#include "runtime/cli.hpp"
#include "runtime/runner.hpp"
#include "tablegen/bridge_family.hpp"
#include "tests/test_files.hpp"
#include "tests/wet_test_support.hpp"

using namespace munsat;
using namespace munsat::runtime;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string tmpdir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("munsat_test_wet_" + tag + "_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d.string();
}

std::string wet_scene(const std::string& extra_stages = "", bool distant = true, std::int64_t wet_steps = 20000) {
  return wet_test::packing_scene(extra_stages, distant, wet_steps);
}

RunOptions quiet() {
  RunOptions o;
  o.quiet = true;
  return o;
}

struct BridgeRef {
  double gap_star, r, ustar, R2;
  std::optional<BridgeProperties> props;
};

// Direct solve of the bridge of pair k at its current gap (gap < 0: contact).
BridgeProperties direct_bridge(const Engine& eng, std::size_t k, double u_c, double& R2, double& gap_m) {
  const double ri = eng.particles().r[eng.pairs.i[k]], rj = eng.particles().r[eng.pairs.j[k]];
  R2 = std::max(ri, rj);
  gap_m = branch_vector(eng, k).norm() - ri - rj;
  tablegen::BridgeFamily fam({R2 / std::min(ri, rj), 0.0, u_c * R2 / wet_test::kGamma});
  auto b = fam.stable_at_gap(std::max(gap_m, 0.0) / R2);
  EXPECT_TRUE(b.has_value());
  return b ? *b : BridgeProperties{};
}

const Runner& wet_packing() {
  static std::unique_ptr<Runner> r = [] {
    auto x = std::make_unique<Runner>(parse_scene(wet_scene(), "wet", {}), quiet());
    x->run();
    return x;
  }();
  return *r;
}

void expect_input_error(const std::function<void()>& f, const std::string& key) {
  try {
    f();
    ADD_FAILURE() << "no InputError for " << key;
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    std::printf("  %s\n", e.what());
  }
}

}  // namespace

TEST(WetPacking, Eq4EqualsEq5WithinLookupBound) {
  const Runner& run = wet_packing();
  const Engine& eng = run.eng;
  ASSERT_TRUE(eng.wet);
  const WetMeasure m = run.wet()->measure(eng);
  ASSERT_GT(m.n_bridges, 50);
  // bound: per bridge, the identity holds for the direct solve (residual ~1e-10); the lookup's
  // Eq. 4 term u*(Vw + Ssw) + (Saw + Gamma) and its Eq. 5 term 2 pi F* l* differ from the direct
  // ones by at most the sums of the quantities' lookup deviations (triangle inequality).
  double bound = 0.0, bound_closed = 0.0;
  std::int64_t nb = 0;
  for (std::size_t k = 0; k < eng.pairs.size(); ++k) {
    if (!eng.pairs.bridge[k]) continue;
    ++nb;
    double R2 = 0, gap = 0;
    const BridgeProperties d = direct_bridge(eng, k, wet_test::kUc, R2, gap);
    const BridgeProperties l = eng.pairs.capillary.bridge[k].properties(gap);
    const double u = d.ustar, ls = 1.0 / d.r + 1.0 + std::max(gap, 0.0) / R2;
    auto dev = [&](double (*get)(const AxialTensor&), bool closed) {
      double e = std::abs(u * (get(l.mu_Vw) - get(d.mu_Vw))) + std::abs(get(l.mu_Saw) - get(d.mu_Saw));
      if (!closed) e += std::abs(u * (get(l.mu_Ssw) - get(d.mu_Ssw))) + std::abs(get(l.mu_Gamma) - get(d.mu_Gamma));
      return e;
    };
    auto ax = +[](const AxialTensor& t) { return t.axial; };
    auto tr = +[](const AxialTensor& t) { return t.transverse; };
    const double dF = 2.0 * kPi * ls * std::abs(l.force - d.force);
    const double res = d.identity_residual * 2.0 * kPi * d.force * ls;
    const double s = wet_test::kGamma * R2 * R2;
    bound += s * std::hypot(dev(ax, false) + dF + res, std::sqrt(2.0) * (dev(tr, false) + res));
    // closed-form mu_Ssw, mu_Gamma: their error comes from the filling angles' interpolation
    const double dd1 = std::abs(l.delta1_deg - d.delta1_deg) * kPi / 180.0,
                 dd2 = std::abs(l.delta2_deg - d.delta2_deg) * kPi / 180.0;
    const double ang = (u * kPi / d.r / d.r / d.r * 2.0 + 4.0 * kPi / d.r / d.r) * dd1 + (u * kPi * 2.0 + 4.0 * kPi) * dd2;
    bound_closed += s * std::hypot(dev(ax, true) + dF + res + ang, std::sqrt(2.0) * (dev(tr, true) + res + ang));
  }
  EXPECT_EQ(nb, m.n_bridges);
  const double iv = 1.0 / eng.volume(), ref = m.sigma_cap_bridge.norm();
  const double rel_bound = bound * iv / ref, rel_bound_c = bound_closed * iv / ref;
  std::printf("random wet packing: %lld bridges, Eq.4 vs Eq.5 relative difference %.3g (bound %.3g), closed-form "
              "mu_Ssw/mu_Gamma %.3g (bound %.3g); overlap effect %.3g\n",
              static_cast<long long>(m.n_bridges), m.rel_eq4_eq5, rel_bound, m.rel_eq4c_eq5, rel_bound_c, m.rel_overlap);
  EXPECT_LE(m.rel_eq4_eq5, rel_bound);
  EXPECT_LE(m.rel_eq4c_eq5, rel_bound_c);
  EXPECT_FALSE(m.check_flag);
  // signs: attractive bridges give a tensile (negative, compression positive) capillary stress,
  // as Bishop's -u_c S_r delta
  EXPECT_LT(m.sigma_cap.trace(), 0.0);
  EXPECT_LT(m.sigma_cap_eq4.trace(), 0.0);
  EXPECT_LT(m.bishop(0, 0), 0.0);
  // the four contributions add up to Eq. 4; theta = 0: mu_Gamma is traceless
  EXPECT_NEAR((m.c_Vw + m.c_Ssw + m.c_Saw + m.c_Gamma - m.sigma_cap_eq4).norm(), 0.0, 1e-12 * ref);
  EXPECT_NEAR(m.c_Gamma.trace(), 0.0, 1e-9 * ref);
}

TEST(WetPacking, KernelCapillaryStressAndTotalStressServo) {
  const Runner& run = wet_packing();
  const WetMeasure m = run.wet()->measure(run.eng);
  // the force pass's Eq. 5 sum (every servo step) equals the output-step measurement
  EXPECT_NEAR((run.eng.sums.sigma_cap - m.sigma_cap).norm(), 0.0, 1e-10 * m.sigma_cap.norm());
  EXPECT_EQ(run.eng.sums.n_bridges, m.n_bridges);
  // the wet stage converged on the TOTAL mean stress, not the contact stress
  const auto& end = run.stage_ends().back();
  ASSERT_EQ(end.stage_type, "wet");
  ASSERT_LT(end.w.n_bridges, 100000);
  double p = 0, q = 0;
  p_q(m.sigma_total, p, q);
  EXPECT_NEAR(p, 20e3, 0.011 * 20e3);
  double pc = 0;
  p_q(run.eng.sums.sigma, pc, q);
  EXPECT_GT(pc, 20e3 * 1.05);  // the contacts carry the capillary pull on top
}

TEST(WetPacking, SaturationMatchesHandSum) {
  const Runner& run = wet_packing();
  const Engine& eng = run.eng;
  const WetMeasure m = run.wet()->measure(eng);
  double vw = 0.0, vs = 0.0;
  for (std::size_t k = 0; k < eng.pairs.size(); ++k) {
    if (!eng.pairs.bridge[k]) continue;
    double R2 = 0, gap = 0;
    vw += direct_bridge(eng, k, wet_test::kUc, R2, gap).volume * R2 * R2 * R2;
  }
  for (double r : eng.particles().r) vs += 4.0 / 3.0 * kPi * r * r * r;
  const double sr = vw / (eng.volume() - vs);
  std::printf("S_r = %.9g, hand sum of direct volumes %.9g (relative %.3g)\n", m.S_r, sr, std::abs(m.S_r - sr) / sr);
  EXPECT_NEAR(m.S_r, sr, 1e-3 * sr);  // the lookup's V* bound
  EXPECT_NEAR(m.water_content, 1000.0 * vw / (2650.0 * vs), 1e-3 * m.water_content);
}

TEST(WetPacking, ChangingCapillaryPressureBreaksTheRightBridges) {
  Engine e = wet_packing().eng;  // a copy: its own lookup below
  WetCoupling wc(wet_test::table_path(), wet_test::kGamma, 0.0, 11.875e-6, 13.125e-6, wet_test::kUc, "u_c");
  wc.set_capillary_pressure(e, wet_test::kUc, "u_c");
  std::vector<std::uint8_t> before = e.pairs.bridge;
  const double uc2 = 3.0 * wet_test::kUc;  // drying: rupture distances shrink
  wc.set_capillary_pressure(e, uc2, "u_c");
  int broken = 0, kept = 0, at_distance = 0;
  for (std::size_t k = 0; k < e.pairs.size(); ++k) {
    if (!before[k]) {
      EXPECT_FALSE(e.pairs.bridge[k]);
      continue;
    }
    const double ri = e.particles().r[e.pairs.i[k]], rj = e.particles().r[e.pairs.j[k]], R2 = std::max(ri, rj);
    const double gap = branch_vector(e, k).norm() - ri - rj;
    if (gap > 0) ++at_distance;
    tablegen::BridgeFamily fam({R2 / std::min(ri, rj), 0.0, uc2 * R2 / wet_test::kGamma});
    const double dr = fam.rupture_gap() * R2;
    if (std::abs(gap - dr) < 1e-4 * dr) continue;  // within the lookup's d_rupt accuracy: either
    EXPECT_EQ(static_cast<bool>(e.pairs.bridge[k]), gap < dr) << "gap " << gap << " d_rupt " << dr;
    (e.pairs.bridge[k] ? kept : broken)++;
  }
  std::printf("u_c x 3: %d bridges broken, %d kept (%d were at a distance)\n", broken, kept, at_distance);
  EXPECT_GT(broken, 0);
  EXPECT_GT(kept, 0);
  // wetting (u_c / 6): rupture distances grow, but no bridge forms at a distance
  before = e.pairs.bridge;
  wc.set_capillary_pressure(e, uc2 / 6.0, "u_c");
  EXPECT_EQ(e.pairs.bridge, before);
  e.compute_forces();
  for (std::size_t k = 0; k < e.pairs.size(); ++k)
    if (e.pairs.bridge[k] && !before[k]) {
      EXPECT_TRUE(e.pairs.touching[k]);
    }
}

TEST(WetPacking, ResumeEqualsUninterrupted) {
  const std::string dir = tmpdir("resume");
  const std::string more = "[[stage]]\ntype = \"strain_path\"\nR = 1.0\nrate = 20.0\ntarget = 0.002\n";
  const std::vector<std::string> ov = {"output.dir=\"" + dir + "\"", "output.checkpoint=\"ck.bin\"", "stage.2.max_steps=300"};
  Runner a(parse_scene(wet_scene(more), "wet", ov), quiet());
  a.run();
  RunOptions o = quiet();
  o.stop_after = a.eng.step - 700;  // inside the strain path, bridges alive
  Runner b(parse_scene(wet_scene(more), "wet", ov), o);
  ASSERT_EQ(b.run(), 1);
  auto c = Runner::from_checkpoint(fs::path(dir) / "ck.bin", {}, quiet());
  c->run();
  EXPECT_EQ(c->eng.step, a.eng.step);
  for (int d = 0; d < 3; ++d) EXPECT_EQ(c->eng.particles().s[d], a.eng.particles().s[d]);
  EXPECT_EQ(c->eng.pairs.bridge, a.eng.pairs.bridge);
  const WetMeasure ma = a.wet()->measure(a.eng), mc = c->wet()->measure(c->eng);
  EXPECT_GT(ma.n_bridges, 0);
  EXPECT_EQ(ma.sigma_cap, mc.sigma_cap);
  EXPECT_EQ(ma.S_r, mc.S_r);
}

// One preparation, stopped in its compaction (--stop-in-stage), then resumed with different later
// stages: a dry strain path (the wet stage skipped), a wet one with another R, a dry triaxial.
// Each branch must be byte for byte the run made from scratch with the same settings: its time
// series (the preparation's rows included) and its final checkpoint.
TEST(WetPacking, BranchesFromOnePreparationEqualSeparateRuns) {
  using munsat::testing::slurp;
  const std::string more = "[[stage]]\ntype = \"strain_path\"\nR = 1.0\nrate = 20.0\ntarget = 0.002\n"
                           "[[stage]]\ntype = \"triaxial\"\nskip = true\nrate = 20.0\ntarget_eps1 = 0.002\n";
  const std::vector<std::string> base = {"output.dir=\".\"", "output.checkpoint=\"ck.bin\"", "output.csv=\"ts.csv\"",
                                         "output.every=50", "stage.2.max_steps=400"};
  const fs::path root = tmpdir("branch");
  const auto run = [&](const fs::path& dir, std::vector<std::string> sets, RunOptions o) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    sets.insert(sets.begin(), base.begin(), base.end());
    o.base_dir = dir.string();
    Runner r(parse_scene(wet_scene(more), "wet", sets), o);
    return r.run();
  };
  // a dry preparation (the wet stage skipped) and a wet one, each stopped in its compaction
  RunOptions stop = quiet();
  stop.stop_in_stage = 1;
  const fs::path prep_dry = root / "prep_dry", prep_wet = root / "prep_wet";
  ASSERT_EQ(run(prep_dry, {"stage.2.skip=true"}, stop), 1);
  ASSERT_EQ(run(prep_wet, {}, stop), 1);
  struct Branch { fs::path prep; std::vector<std::string> prep_sets, sets; };
  const std::vector<Branch> branches = {
      {prep_dry, {"stage.2.skip=true"}, {"stage.3.R=5.0"}},
      {prep_wet, {}, {"stage.3.R=0.2"}},
      {prep_dry, {"stage.2.skip=true"}, {"stage.3.skip=true", "stage.4.skip=false"}}};
  for (std::size_t b = 0; b < branches.size(); ++b) {
    const Branch& br = branches[b];
    const fs::path alone = root / ("alone" + std::to_string(b)), branch = root / ("branch" + std::to_string(b));
    std::vector<std::string> all = br.prep_sets;
    all.insert(all.end(), br.sets.begin(), br.sets.end());
    ASSERT_EQ(run(alone, all, quiet()), 0);
    fs::remove_all(branch);
    fs::create_directories(branch);
    for (const char* f : {"ck.bin", "ts.csv"}) fs::copy_file(br.prep / f, branch / f);
    auto c = Runner::from_checkpoint((branch / "ck.bin").string(), br.sets, quiet());
    EXPECT_EQ(c->run(), 0);
    const std::string ts = slurp(alone / "ts.csv");
    EXPECT_GT(ts.size(), 2000u);
    EXPECT_TRUE(ts == slurp(branch / "ts.csv")) << "time series of branch " << b << " differ: " << alone << ", " << branch;
    EXPECT_TRUE(slurp(alone / "ck.bin") == slurp(branch / "ck.bin")) << "checkpoints of branch " << b << " differ";
  }
  // a run cannot lose or gain its wet stages on resume (its columns and table are fixed)
  expect_input_error([&] { Runner::from_checkpoint((prep_wet / "ck.bin").string(), {"stage.2.skip=true"}, quiet()); },
                     "--set");
  expect_input_error([&] { Runner::from_checkpoint((prep_dry / "ck.bin").string(), {"stage.2.skip=false"}, quiet()); },
                     "--set");
  // the settings of the running stage (or an earlier one) cannot change on resume
  expect_input_error([&] { Runner::from_checkpoint((prep_dry / "ck.bin").string(), {"stage.1.p=1e4"}, quiet()); },
                     "--set stage.1.p");
  // a stage index the scene does not have
  RunOptions bad = quiet();
  bad.stop_in_stage = 9;
  expect_input_error([&] { run(root / "bad", {}, bad); }, "--stop-in-stage");
  EXPECT_FALSE(fs::exists(root / "bad" / "ts.csv"));  // refused before any output is opened
}

TEST(WetPacking, DrySceneLoadsNoTable) {
  const int before = WetCoupling::lookups_loaded().load();
  // a table named but no wet stage: never opened (the file does not even exist)
  const std::string dry = R"([material]
table = "/nonexistent/never_opened.h5"
[particles]
count = 30
[output]
csv = ""
checkpoint = ""
progress_interval = 0
[[stage]]
type = "generate"
porosity = 0.7
[[stage]]
type = "compact"
p = 20.0e3
max_steps = 300
)";
  Runner r(parse_scene(dry, "dry", {}), quiet());
  r.run();
  EXPECT_EQ(r.wet(), nullptr);
  EXPECT_FALSE(r.eng.wet);
  EXPECT_EQ(WetCoupling::lookups_loaded().load(), before);
  EXPECT_FALSE(r.stage_ends().back().wet);
}

TEST(WetPacking, BadInputClearErrors) {
  auto make = [](const std::vector<std::string>& ov) { Runner r(parse_scene(wet_scene(), "wet", ov), quiet()); };
  expect_input_error([&] { make({"material.contact_angle=70.0"}); }, "material.contact_angle");
  expect_input_error([&] { make({"particles.radius_min=5e-6"}); }, "particles.radius_min/radius_max");
  expect_input_error([&] { make({"stage.2.u_c=0.0"}); }, "stage.2.u_c");
  expect_input_error([&] { make({"stage.2.u_c=-5.0"}); }, "stage.2.u_c");
  expect_input_error([&] { make({"stage.2.u_c=1.0e7"}); }, "stage.2.u_c");  // u* ~ 1700 > 160
  expect_input_error([&] { make({"material.table=\"/nonexistent/table.h5\""}); }, "material.table");
  expect_input_error([&] { make({"material.surface_tension=-1.0"}); }, "material.surface_tension");
  // a later wet stage (drying path) is checked against the table before the run starts
  expect_input_error([&] { Runner r(parse_scene(wet_scene("[[stage]]\ntype = \"wet\"\nu_c = 1.0e7\n"), "wet", {}), quiet()); },
                     "stage.3.u_c");
  // a wet stage without a table gets one made for it (material.table = "auto"); its tolerance is checked
  EXPECT_TRUE(parse_scene("[[stage]]\ntype = \"generate\"\n[[stage]]\ntype = \"wet\"\nu_c = 1.0\n", "s", {}).table.empty());
  expect_input_error([&] { parse_scene("[material]\ntable_tolerance = 0.5\n[[stage]]\ntype = \"generate\"\n[[stage]]\ntype = \"wet\"\nu_c = 1.0\n", "s", {}); },
                     "material.table_tolerance");
  expect_input_error([&] { parse_scene("[material]\ntable = \"x.h5\"\n[[stage]]\ntype = \"generate\"\n[[stage]]\ntype = \"wet\"\n", "s", {}); },
                     "stage.1.u_c");
  // munsat-run exits with status 2
  const std::string dir = tmpdir("cli");
  const std::string f = (fs::path(dir) / "bad.toml").string();
  {
    std::ofstream o(f);
    o << wet_scene();
  }
  std::vector<std::string> args = {"munsat-run", f, "--quiet", "--set", "material.table=\"/nonexistent/t.h5\""};
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  EXPECT_EQ(run_cli(static_cast<int>(argv.size()), argv.data()), 2);
}

// The wet kernel (bridge formation inside the chunked force pass) and the wet measurements keep
// the result bitwise independent of the thread count.
TEST(WetPacking, OneAndTwoThreadsGiveBitwiseIdenticalResults) {
  const std::string scene = R"([material]
table = ")" + wet_test::table_path() + R"("
[particles]
count = 1500
[output]
every = 200
checkpoint = ""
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
type = "wet"
u_c = 116800.0
form_distant = true
max_steps = 300
[[stage]]
type = "strain_path"
R = 0.5
rate = 50.0
target = 0.5
max_steps = 600
)";
  std::string csv[2];
  std::vector<double> s0[2];
  for (int t = 1; t <= 2; ++t) {
    const std::string dir = tmpdir("threads" + std::to_string(t));
    RunOptions o = quiet();
    o.threads = t;
    Runner r(parse_scene(scene, "wet", {"output.dir=\"" + dir + "\""}), o);
    r.run();
    ASSERT_GT(r.wet()->measure(r.eng).n_bridges, 1000);
    std::ifstream in(fs::path(dir) / "timeseries.csv");
    csv[t - 1].assign(std::istreambuf_iterator<char>(in), {});
    s0[t - 1] = r.eng.particles().s[0];
  }
  omp_set_num_threads(2);
  EXPECT_GT(csv[0].size(), 1000u);
  EXPECT_EQ(csv[0], csv[1]);
  EXPECT_EQ(s0[0], s0[1]);
}
