// The paper reproduction end to end at smoke size: scripts/paper.py --smoke runs the 16
// strain paths and 2 triaxial tests on 300-sphere dense and loose packings, dry and wet, and
// scripts/plot_paper.py writes Table 1, the summary and Figs. 2-6. Asserted: the run completes,
// the Table 1 quantities lie within loose physical bounds (small samples: not the paper's values,
// which the full set is compared with in examples/paper/results/table1.md), the dry and wet twins
// share their packing exactly, Eq. 4 matches Eq. 5 and Bishop's estimate is below Eq. 4's; the
// statistics over seeds are identities on one seed and on two copies of it (mean = the value,
// standard deviation 0), and a packed set gives the same results as the folder, byte for byte.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"
#include "test_files.hpp"
#include "wet_test_support.hpp"

namespace {
namespace fs = std::filesystem;

struct SmokeSet {
  fs::path out;
  int exit_status = -1;
  std::string log;
  nlohmann::json summary;
};

SmokeSet run_smoke_set() {
  SmokeSet r;
  {
    r.out = fs::temp_directory_path() / ("munsat_test_paper_" + std::to_string(getpid()));
    fs::remove_all(r.out);
    const std::string args = std::string(MUNSAT_SOURCE_DIR) + "/scripts/paper.py --smoke --jobs 2 --build " +
                             MUNSAT_BINARY_DIR + " --out " + r.out.string() + " --table " + wet_test::table_path();
    const auto res = munsat::testing::run_cli("/usr/bin/python3", args);
    r.exit_status = res.exit_status;
    r.log = res.out + res.err;
    std::ifstream f(r.out / "results" / "summary.json");
    if (f) r.summary = nlohmann::json::parse(f);
  }
  return r;
}

// One test (one process: gtest_discover_tests runs every TEST in its own) for the whole set.
TEST(PaperSmoke, SmokeSetRunsAndTable1LiesWithinPhysicalBounds) {
  const SmokeSet s = run_smoke_set();
  ASSERT_EQ(s.exit_status, 0) << s.log;
  ASSERT_FALSE(s.summary.is_null()) << s.log;
  EXPECT_EQ(s.summary["set"]["runs"].get<int>(), 18);  // 2 packings x 2 states x 4 paths + 2 triaxials
  for (const char* f : {"table1.md", "fig2_dense_R0_R1.png", "fig3_dense_R5_R02.png", "fig4_loose_R0_R1.png",
                        "fig5_loose_R5_R02.png", "fig6_capillary_stress.png"}) {
    const fs::path p = s.out / "results" / f;
    ASSERT_TRUE(fs::exists(p)) << p;
    EXPECT_GT(fs::file_size(p), 1000u) << p;
  }

  // one seed (scripts/paper.py's seed1/ sub-folder)
  ASSERT_EQ(s.summary["seeds"], nlohmann::json::array({"seed1"}));
  const auto& seed = s.summary["per_seed"]["seed1"];
  const auto& ours = seed["table1"]["ours"];
  for (const char* k : {"dense_dry", "dense_wet", "loose_dry", "loose_wet"}) {
    ASSERT_TRUE(ours.contains(k)) << k;
    const auto& o = ours[k];
    EXPECT_GT(o["porosity"].get<double>(), 0.33) << k;  // random packings of near-equal spheres
    EXPECT_LT(o["porosity"].get<double>(), 0.47) << k;
    // without rattlers, a packing of stiff frictional spheres needs at least the frictional
    // isostatic 4 contacts per sphere to hold its stress, and has at most the frictionless 6 plus
    // a little for the overlaps
    EXPECT_GT(o["coordination_mech"].get<double>(), 4.0) << k;
    EXPECT_LT(o["coordination_mech"].get<double>(), 6.5) << k;
    EXPECT_LE(o["coordination"].get<double>(), o["coordination_mech"].get<double>()) << k;  // rattlers: 0-1 contacts
    // the twins share one packing: every strain path of a sample starts from the same state, bitwise
    EXPECT_GE(o["runs_sharing_this_sample"].get<int>(), 4) << k;
    EXPECT_EQ(o["twin_spread"].get<double>(), 0.0) << k;
  }
  // imposed stresses (servo tolerance 0.2 % in the paper scenes)
  EXPECT_NEAR(ours["dense_dry"]["p_kPa"].get<double>(), 20.6, 0.01 * 20.6);
  EXPECT_NEAR(ours["loose_dry"]["p_kPa"].get<double>(), 17.3, 0.01 * 17.3);
  EXPECT_NEAR(ours["dense_wet"]["p_kPa"].get<double>(), 10.0, 0.1);
  EXPECT_NEAR(ours["loose_wet"]["p_kPa"].get<double>(), 10.0, 0.1);
  // dense is denser and better connected than loose
  EXPECT_LT(ours["dense_dry"]["porosity"].get<double>() + 0.02, ours["loose_dry"]["porosity"].get<double>());
  EXPECT_GT(ours["dense_dry"]["coordination"].get<double>(), ours["loose_dry"]["coordination"].get<double>() + 0.5);
  // S_r in the pendular range; more bridges per void volume in the dense packing
  for (const char* k : {"dense_wet", "loose_wet"}) {
    EXPECT_GT(ours[k]["S_r_pct"].get<double>(), 0.2) << k;
    EXPECT_LT(ours[k]["S_r_pct"].get<double>(), 1.5) << k;
  }
  EXPECT_GT(ours["dense_wet"]["S_r_pct"].get<double>(), ours["loose_wet"]["S_r_pct"].get<double>());

  // capillary stress: Eq. 4 = Eq. 5, Bishop below
  const auto& cap = seed["capillary"];
  ASSERT_EQ(cap.size(), 8u);
  for (const auto& [k, c] : cap.items()) {
    EXPECT_LT(c["worst_rel_eq4_eq5"].get<double>(), 1e-3) << k;  // the small test table's V* bound
    EXPECT_LT(c["p_cap_eq4_start_kPa"].get<double>(), 0.0) << k;  // tensile (compression positive)
    const double b = c["bishop_over_eq4_start"].get<double>();
    EXPECT_GT(b, 0.0) << k;  // same sign ...
    EXPECT_LT(b, 1.0) << k;  // ... and smaller: Bishop underestimates p_cap in the pendular regime
  }
  for (const char* p : {"dense", "loose"}) {
    ASSERT_TRUE(seed["mohr_coulomb"].contains(p)) << p;
    const double phi = seed["mohr_coulomb"][p]["phi_deg"].get<double>();
    EXPECT_GT(phi, 0.0) << p;
    EXPECT_LT(phi, 45.0) << p;
  }

  // the set packed into one file (scripts/paper_archive.py) gives the same table and summary,
  // byte for byte, from that file alone
  const fs::path archive = s.out / "set.tar.xz";
  const std::string src = MUNSAT_SOURCE_DIR;
  const auto pack = munsat::testing::run_cli(
      "/usr/bin/python3", src + "/scripts/paper_archive.py " + s.out.string() + " " + archive.string());
  ASSERT_EQ(pack.exit_status, 0) << pack.out << pack.err;
  const auto replot = munsat::testing::run_cli("/usr/bin/python3", src + "/scripts/plot_paper.py " + archive.string() +
                                                                       " " + (s.out / "from_archive").string() +
                                                                       " --no-plots");
  ASSERT_EQ(replot.exit_status, 0) << replot.out << replot.err;
  // ... and so do its parts, one file per seed and packing, unpacked together
  const fs::path parts = s.out / "parts";
  const auto pack_parts = munsat::testing::run_cli(
      "/usr/bin/python3", src + "/scripts/paper_archive.py " + s.out.string() + " " + parts.string());
  ASSERT_EQ(pack_parts.exit_status, 0) << pack_parts.out << pack_parts.err;
  EXPECT_TRUE(fs::is_regular_file(parts / "seed1_dense.tar.xz"));
  EXPECT_TRUE(fs::is_regular_file(parts / "seed1_loose.tar.xz"));
  // a folder that already holds parts is refused, naming it, and left as it was
  const auto repack = munsat::testing::run_cli(
      "/usr/bin/python3", src + "/scripts/paper_archive.py " + s.out.string() + " " + parts.string());
  EXPECT_NE(repack.exit_status, 0);
  EXPECT_NE(repack.err.find(parts.string()), std::string::npos) << repack.err;
  EXPECT_TRUE(fs::is_regular_file(parts / "seed1_dense.tar.xz"));
  const auto replot_parts = munsat::testing::run_cli(
      "/usr/bin/python3",
      src + "/scripts/plot_paper.py " + parts.string() + " " + (s.out / "from_parts").string() + " --no-plots");
  ASSERT_EQ(replot_parts.exit_status, 0) << replot_parts.out << replot_parts.err;
  // parts of different sets (here one part's set.json edited) are refused, naming the file, and
  // nothing is written
  const fs::path mixed = s.out / "parts_mixed";
  fs::remove_all(mixed);
  fs::copy(parts, mixed);
  const auto edit = munsat::testing::run_cli(
      "/usr/bin/python3",
      "-c \"import io, sys, tarfile; p = sys.argv[1]; t = tarfile.open(p); m = [(i, t.extractfile(i).read()) for i in "
      "t.getmembers()]; t.close(); w = tarfile.open(p, 'w:xz'); [(setattr(i, 'size', len(d + b' ')), "
      "w.addfile(i, io.BytesIO(d + b' '))) if i.name == 'set.json' else w.addfile(i, io.BytesIO(d)) for i, d in m]; "
      "w.close()\" " + (mixed / "seed1_loose.tar.xz").string());
  ASSERT_EQ(edit.exit_status, 0) << edit.err;
  const auto replot_mixed = munsat::testing::run_cli(
      "/usr/bin/python3",
      src + "/scripts/plot_paper.py " + mixed.string() + " " + (s.out / "from_mixed").string() + " --no-plots");
  EXPECT_NE(replot_mixed.exit_status, 0);
  EXPECT_NE(replot_mixed.err.find("set.json differs from the one another part holds"), std::string::npos)
      << replot_mixed.err;
  EXPECT_FALSE(fs::exists(s.out / "from_mixed"));
  for (const char* f : {"table1.md", "summary.json"}) {
    const std::string direct = munsat::testing::slurp(s.out / "results" / f);
    EXPECT_FALSE(direct.empty()) << f;
    EXPECT_EQ(direct, munsat::testing::slurp(s.out / "from_archive" / f)) << f;
    EXPECT_EQ(direct, munsat::testing::slurp(s.out / "from_parts" / f)) << f;
  }
  // over one seed: the mean is the seed's value, no standard deviation
  const auto& t1 = s.summary["over_seeds"]["table1"];
  for (const char* k : {"dense_dry", "dense_wet", "loose_dry", "loose_wet"}) {
    for (const char* q : {"p_kPa", "porosity", "coordination", "coordination_mech"}) {
      EXPECT_EQ(t1[k][q]["mean"], ours[k][q]) << k << " " << q;
      EXPECT_TRUE(t1[k][q]["sd"].is_null()) << k << " " << q;
      EXPECT_EQ(t1[k][q]["n"].get<int>(), 1) << k << " " << q;
    }
  }

  // the same set twice as a set with one sub-folder per seed: both seeds analysed as the single
  // one, mean = the value and standard deviation 0 for every quantity; packed and replotted, the
  // same bytes
  const fs::path two = s.out.string() + "_seeds";
  fs::remove_all(two);
  fs::create_directories(two);
  fs::create_directory_symlink(s.out / "seed1", two / "seed1");
  fs::create_directory_symlink(s.out / "seed1", two / "seed2");
  const auto plot2 = munsat::testing::run_cli(
      "/usr/bin/python3",
      src + "/scripts/plot_paper.py " + two.string() + " " + (two / "results").string() + " --no-plots");
  ASSERT_EQ(plot2.exit_status, 0) << plot2.out << plot2.err;
  const auto summary2 = nlohmann::json::parse(munsat::testing::slurp(two / "results" / "summary.json"));
  ASSERT_EQ(summary2["seeds"], nlohmann::json::array({"seed1", "seed2"}));
  auto s1 = summary2["per_seed"]["seed1"];
  EXPECT_EQ(s1, summary2["per_seed"]["seed2"]);
  auto seed_alone = seed;  // the per-seed record without its set.json (the seed folders have none)
  s1.erase("set");
  seed_alone.erase("set");
  EXPECT_EQ(s1, seed_alone);
  for (const auto& [k, rows] : summary2["over_seeds"]["table1"].items()) {
    for (const auto& [q, e] : rows.items()) {
      if (!e.is_object() || e["n"].get<int>() == 0) continue;
      EXPECT_EQ(e["n"].get<int>(), 2) << k << " " << q;
      EXPECT_EQ(e["mean"], seed["table1"]["ours"][k][q]) << k << " " << q;
      EXPECT_EQ(e["sd"].get<double>(), 0.0) << k << " " << q;
    }
  }
  for (const auto& [packing, t] : summary2["over_seeds"]["triaxial"].items()) {
    EXPECT_EQ(t["phi_deg"]["mean"], seed["mohr_coulomb"][packing]["phi_deg"]) << packing;
    EXPECT_EQ(t["phi_deg"]["sd"].get<double>(), 0.0) << packing;
  }
  const fs::path archive2 = two / "set.tar.xz";
  const auto pack2 = munsat::testing::run_cli(
      "/usr/bin/python3", src + "/scripts/paper_archive.py " + two.string() + " " + archive2.string());
  ASSERT_EQ(pack2.exit_status, 0) << pack2.out << pack2.err;
  const auto replot2 = munsat::testing::run_cli(
      "/usr/bin/python3", src + "/scripts/plot_paper.py " + archive2.string() + " " + (two / "from_archive").string() +
                              " --no-plots");
  ASSERT_EQ(replot2.exit_status, 0) << replot2.out << replot2.err;
  for (const char* f : {"table1.md", "summary.json"}) {
    const std::string direct = munsat::testing::slurp(two / "results" / f);
    EXPECT_FALSE(direct.empty()) << f;
    EXPECT_EQ(direct, munsat::testing::slurp(two / "from_archive" / f)) << f;
  }
  if (!::testing::Test::HasFailure()) {
    fs::remove_all(two);
    fs::remove_all(s.out);
  }
}

TEST(PaperSmoke, BadArgumentsAreRejected) {
  const auto r = munsat::testing::run_cli("/usr/bin/python3", std::string(MUNSAT_SOURCE_DIR) +
                                                                   "/scripts/paper.py --smoke --jobs 0 --build " +
                                                                   MUNSAT_BINARY_DIR);
  EXPECT_NE(r.exit_status, 0);
  EXPECT_NE(r.err.find("--jobs"), std::string::npos) << r.err;
  const auto r2 = munsat::testing::run_cli("/usr/bin/python3", std::string(MUNSAT_SOURCE_DIR) +
                                                                    "/scripts/paper.py --smoke --build /nonexistent");
  EXPECT_NE(r2.exit_status, 0);
  EXPECT_NE(r2.err.find("/nonexistent"), std::string::npos) << r2.err;
  // an unknown test name: refused before anything runs, naming it and the allowed names
  const auto r4 = munsat::testing::run_cli("/usr/bin/python3", std::string(MUNSAT_SOURCE_DIR) +
                                                                    "/scripts/paper.py --smoke --tests loose_dry_R7 --build " +
                                                                    MUNSAT_BINARY_DIR);
  EXPECT_NE(r4.exit_status, 0);
  EXPECT_NE(r4.err.find("loose_dry_R7"), std::string::npos) << r4.err;
  EXPECT_NE(r4.err.find("loose_dry_triaxial"), std::string::npos) << r4.err;
  // a file that is not a packed set: a message naming it, a non-zero exit, no traceback
  const fs::path bad = fs::temp_directory_path() / ("munsat_test_paper_bad_" + std::to_string(getpid()) + ".tar.xz");
  std::ofstream(bad) << "not an archive";
  const auto r3 = munsat::testing::run_cli("/usr/bin/python3", std::string(MUNSAT_SOURCE_DIR) + "/scripts/plot_paper.py " +
                                                                    bad.string() + " " + bad.string() + ".results");
  EXPECT_NE(r3.exit_status, 0);
  EXPECT_NE(r3.err.find(bad.string()), std::string::npos) << r3.err;
  EXPECT_EQ(r3.err.find("Traceback"), std::string::npos) << r3.err;
  fs::remove(bad);
}

}  // namespace
