// scripts/plot_paper.py over a set with one sub-folder per seed, on a synthetic set whose curves are
// given in closed form (tests/fixtures/paper_synthetic_set.py): every reported number is asserted
// against its value from those formulas (means and standard deviations over the seeds, the ratios at
// ||eps|| = 2, 5, 10 %, the starts and the drop, the triaxial peak/plateau tests and the
// Mohr-Coulomb angle, the exceedance of the line, the preparation run and the half-rate run of one
// seed); one seed alone gives the same per-seed numbers, and the packed set the same files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"
#include "test_files.hpp"

namespace {
namespace fs = std::filesystem;
const std::string kSrc = MUNSAT_SOURCE_DIR;
constexpr double kTight = 1e-12;

double phi_deg(double M) { return std::asin(3 * M / (6 + M)) * 180.0 / M_PI; }

nlohmann::json plot(const fs::path& set, const fs::path& results) {
  const auto r = munsat::testing::run_cli("/usr/bin/python3", kSrc + "/scripts/plot_paper.py " + set.string() + " " +
                                                                   results.string() + " --no-plots");
  EXPECT_EQ(r.exit_status, 0) << r.out << r.err;
  return nlohmann::json::parse(munsat::testing::slurp(results / "summary.json"));
}

TEST(PaperSeeds, SyntheticSetOverSeedsGivesTheClosedFormNumbers) {
  const fs::path out = fs::temp_directory_path() / ("munsat_test_paper_seeds_" + std::to_string(getpid()));
  fs::remove_all(out);
  const auto gen = munsat::testing::run_cli("/usr/bin/python3", kSrc + "/tests/fixtures/paper_synthetic_set.py " +
                                                                     (out / "set").string());
  ASSERT_EQ(gen.exit_status, 0) << gen.out << gen.err;
  const auto s = plot(out / "set", out / "results");
  ASSERT_EQ(s["seeds"], nlohmann::json::array({"seed1", "seed2", "seed3"}));
  EXPECT_TRUE(s["notes"].empty()) << s["notes"];  // each folder's runs set its own packing seed
  const auto& o = s["over_seeds"];

  // Table 1: porosity 0.35, 0.36, 0.37 -> mean 0.36, sd 0.01 (paper 0.370: not within 0.005; one seed is)
  const auto& por = o["table1"]["dense_dry"]["porosity"];
  EXPECT_NEAR(por["mean"].get<double>(), 0.36, kTight);
  EXPECT_NEAR(por["sd"].get<double>(), 0.01, kTight);
  EXPECT_NEAR(por["diff_of_mean"].get<double>(), -0.01, kTight);
  EXPECT_FALSE(por["within"].get<bool>());
  EXPECT_EQ(por["seeds_within"].get<int>(), 1);
  EXPECT_FALSE(o["all_means_within_tolerance"].get<bool>());
  // S_r 0.81, 0.82, 0.83 % against 0.85: within 0.1 point
  const auto& sr = o["table1"]["dense_wet"]["S_r_pct"];
  EXPECT_NEAR(sr["mean"].get<double>(), 0.82, kTight);
  EXPECT_NEAR(sr["sd"].get<double>(), 0.01, kTight);
  EXPECT_TRUE(sr["within"].get<bool>());
  EXPECT_EQ(sr["seeds_within"].get<int>(), 3);
  // the three coordination rules, no pass/fail; the near-pair one only where the column exists
  const auto& t1 = o["table1"]["dense_dry"];
  EXPECT_NEAR(t1["coordination"]["mean"].get<double>(), 6.2, kTight);
  EXPECT_NEAR(t1["coordination_mech"]["mean"].get<double>(), 6.4, kTight);
  EXPECT_FALSE(t1["coordination"].contains("within"));
  EXPECT_EQ(t1["coordination_near"]["n"].get<int>(), 1);
  EXPECT_NEAR(t1["coordination_near"]["mean"].get<double>(), 7.2, kTight);
  EXPECT_TRUE(t1["coordination_near"]["per_seed"]["seed1"].is_null());
  EXPECT_NEAR(t1["coordination_near"]["diff_of_mean"].get<double>(), 7.2 - 6.62, kTight);
  EXPECT_EQ(t1["twin_spread_max"].get<double>(), 0.0);  // seed 1's R5 path: the preparation run's rows
  EXPECT_EQ(s["per_seed"]["seed1"]["table1"]["ours"]["dense_dry"]["runs_sharing_this_sample"].get<int>(), 3);

  for (int k = 1; k <= 3; ++k) {
    const std::string seed = "seed" + std::to_string(k);
    const double pk = 20.6e3 * (1 + 0.001 * k);  // the seed's dry p0
    for (const double e : {0.02, 0.05, 0.10}) {
      const std::string at = e == 0.02 ? "0.02" : e == 0.05 ? "0.05" : "0.1";
      const auto& cap = o["capillary"]["dense_R1"][at];
      EXPECT_NEAR(cap["q_over_p_cap"]["per_seed"][seed].get<double>(), 0.1 * (1 + e), 1e-12) << seed << " " << e;
      EXPECT_NEAR(cap["bishop_over_eq4"]["per_seed"][seed].get<double>(), 0.1, 1e-12) << seed << " " << e;
      const auto& ag = o["dry_wet_agreement"]["dense_R1"][at];
      EXPECT_NEAR(ag["dp_over_p0"]["per_seed"][seed].get<double>(), 1e3 / pk, 1e-12) << seed << " " << e;
      EXPECT_NEAR(ag["dq_over_p0"]["per_seed"][seed].get<double>(), 0.5e3 / pk, 1e-12) << seed << " " << e;
      EXPECT_NEAR(ag["dp_over_p_dry"]["per_seed"][seed].get<double>(), 1e3 / (pk * (1 + 10 * e)), 1e-12) << seed;
      EXPECT_NEAR(ag["dq_over_p_dry"]["per_seed"][seed].get<double>(), 0.5e3 / (pk * (1 + 10 * e)), 1e-12) << seed;
    }
    // starts: preparation end 0.001 k off the target, first row 0.002 (wet: 0 and 0.002)
    const auto& st = s["per_seed"][seed]["starts"];
    for (const char* path : {"dense_dry_R0", "dense_dry_R1", "dense_dry_R5"}) {
      EXPECT_NEAR(st[path]["dev_prep_end"].get<double>(), 0.001 * k, 1e-12) << seed << " " << path;
      EXPECT_NEAR(st[path]["dev_first"].get<double>(), 0.002, 1e-12) << seed << " " << path;
    }
    EXPECT_NEAR(st["dense_wet_R1"]["dev_prep_end"].get<double>(), 0.0, 1e-12) << seed;
    EXPECT_NEAR(st["dense_wet_R1"]["dev_first"].get<double>(), 0.002, 1e-12) << seed;
    EXPECT_TRUE(st["dense_dry_R0"]["drop_at_start"].get<bool>()) << seed;
    EXPECT_NEAR(st["dense_dry_R0"]["drop_eps_norm"].get<double>(), 0.005, 1e-12) << seed;
    for (const char* path : {"dense_dry_R1", "dense_dry_R5", "dense_wet_R1"})
      EXPECT_FALSE(st[path]["drop_at_start"].get<bool>()) << seed << " " << path;
    // triaxials: dense q/p peaks at Mk (eps1 = 5 %), 20 % below it at the end; loose: a peak of
    // 0.66, then a plateau at 0.6
    const double Mk = 1 + 0.01 * (k - 2);
    const auto& mc = s["per_seed"][seed]["mohr_coulomb"];
    EXPECT_NEAR(mc["dense"]["M_compression"].get<double>(), Mk, 1e-12) << seed;
    EXPECT_NEAR(mc["dense"]["eps1_at_peak"].get<double>(), 0.05, 1e-12) << seed;
    EXPECT_NEAR(mc["dense"]["end_below_peak"].get<double>(), 0.2, 1e-12) << seed;
    EXPECT_TRUE(mc["dense"]["true_peak"].get<bool>()) << seed;
    EXPECT_FALSE(mc["dense"]["is_plateau"].get<bool>()) << seed;
    EXPECT_NEAR(mc["dense"]["phi_deg"].get<double>(), phi_deg(Mk), 1e-9) << seed;
    EXPECT_TRUE(mc["loose"]["true_peak"].get<bool>()) << seed;  // 0.66, then 0.6 to the end
    EXPECT_NEAR(mc["loose"]["peak_q_over_p"].get<double>(), 0.66, 1e-12) << seed;
    EXPECT_TRUE(mc["loose"]["is_plateau"].get<bool>()) << seed;
    EXPECT_NEAR(mc["loose"]["plateau_q_over_p"].get<double>(), 0.6, 1e-12) << seed;
    EXPECT_NEAR(mc["loose"]["M_compression"].get<double>(), 0.6, 1e-12) << seed;  // the line from the plateau
    EXPECT_NEAR(mc["loose"]["phi_deg"].get<double>(), phi_deg(0.6), 1e-9) << seed;
    // volumetric strain over the last 3 %: dense eps_v = -0.2 eps1 (slope -0.2), loose constant;
    // 5 % windows of eps1 over the 15 % test: 0-5, 5-10, 10-15 %, the loose one at q/p 0.6 and
    // eps_v 0.024 in the last (every row there past 8 %)
    EXPECT_NEAR(mc["dense"]["plateau_deps_v_deps1"].get<double>(), -0.2, 1e-9) << seed;
    EXPECT_NEAR(mc["loose"]["plateau_deps_v_deps1"].get<double>(), 0.0, 1e-12) << seed;
    for (const char* packing : {"dense", "loose"}) {
      const auto& w = mc[packing]["windows"];
      ASSERT_EQ(w.size(), 3u) << seed << " " << packing;
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(w[j]["eps1_from"].get<double>(), 0.05 * j, 1e-12) << seed << " " << packing;
        EXPECT_NEAR(w[j]["eps1_to"].get<double>(), 0.05 * (j + 1), 1e-12) << seed << " " << packing;
      }
    }
    EXPECT_NEAR(mc["loose"]["windows"][2]["q_over_p"].get<double>(), 0.6, 1e-12) << seed;
    EXPECT_NEAR(mc["loose"]["windows"][2]["eps_v"].get<double>(), 0.024, 1e-12) << seed;
    // q/p = 1.2 along R5 exceeds both lines; 0.5 along R1 neither
    const auto& mb = o["mc_bound"];
    EXPECT_NEAR(mb["dense_dry_R5"]["dense"]["per_seed"][seed].get<double>(), 1.2 / Mk, 1e-12) << seed;
    EXPECT_NEAR(mb["dense_dry_R5"]["loose"]["per_seed"][seed].get<double>(), 2.0, 1e-12) << seed;
    EXPECT_NEAR(mb["dense_dry_R1"]["dense"]["per_seed"][seed].get<double>(), 0.5 / Mk, 1e-12) << seed;
  }
  EXPECT_EQ(o["mc_bound"]["dense_dry_R5"]["dense"]["seeds_above"], nlohmann::json::array({"seed1", "seed2", "seed3"}));
  EXPECT_TRUE(o["mc_bound"]["dense_dry_R1"]["dense"]["seeds_above"].empty());
  // phi over the seeds: the mean of the three angles
  EXPECT_NEAR(o["triaxial"]["dense"]["phi_deg"]["mean"].get<double>(),
              (phi_deg(0.99) + phi_deg(1.0) + phi_deg(1.01)) / 3, 1e-9);
  // largest start deviations and the worst |Eq. 4 - Eq. 5| (1e-7 k): seed 3
  EXPECT_NEAR(o["starts"]["largest"]["dev_prep_end"]["value"].get<double>(), 0.003, 1e-12);
  EXPECT_EQ(o["starts"]["largest"]["dev_prep_end"]["seed"], "seed3");
  EXPECT_EQ(o["starts"]["drops"].size(), 3u);
  EXPECT_NEAR(o["worst_rel_eq4_eq5"]["value"].get<double>(), 3e-7, 1e-20);
  EXPECT_EQ(o["worst_rel_eq4_eq5"]["seed"], "seed3");
  // the half-rate run (seed 3 only): the same rows as the base run, so no difference
  ASSERT_TRUE(o["rate_check"].contains("dense_dry_R1"));
  const auto& rc = o["rate_check"]["dense_dry_R1"]["max_dq_over_scale"];
  EXPECT_EQ(rc["n"].get<int>(), 1);
  EXPECT_EQ(rc["per_seed"]["seed3"].get<double>(), 0.0);
  // the preparation run is no path
  EXPECT_FALSE(s["per_seed"]["seed1"]["starts"].contains("dense_prep"));

  // one seed's folder alone: the same numbers for that seed
  const auto s2 = plot(out / "set" / "seed2", out / "results_seed2");
  ASSERT_EQ(s2["seeds"], nlohmann::json::array({"seed2"}));
  auto multi2 = s["per_seed"]["seed2"];
  multi2.erase("set");
  EXPECT_EQ(s2["per_seed"]["seed2"], multi2);

  // packed (scripts/paper_archive.py) and recomputed from the file: the same bytes
  const auto pack = munsat::testing::run_cli("/usr/bin/python3", kSrc + "/scripts/paper_archive.py " +
                                                                      (out / "set").string() + " " +
                                                                      (out / "set.tar.xz").string());
  ASSERT_EQ(pack.exit_status, 0) << pack.out << pack.err;
  plot(out / "set.tar.xz", out / "from_archive");
  for (const char* f : {"table1.md", "summary.json"}) {
    EXPECT_EQ(munsat::testing::slurp(out / "results" / f), munsat::testing::slurp(out / "from_archive" / f)) << f;
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(out);
}

}  // namespace
