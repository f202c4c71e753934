// pair_style capillary/munsat on two spheres: the force LAMMPS applies (and single()) equals
// the C library's and `munsat-tablegen query`'s; the bridge forms at contact, breaks at d_rupt and
// does not re-form at a distance; bad input stops LAMMPS with a message naming the value.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lammps/tests/lammps_test_support.hpp"
#include "munsat/capillary.h"
#include "tests/wet_test_support.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kR1 = 11.5e-6, kR2 = 12.5e-6, kTheta = 15.0;

// Two spheres (R1 at the origin, R2 on +x, 1e-8 m overlap) under PAIR_STYLE (the whole line's arguments).
std::string header_style(const std::string& pair_style, double skin) {
  return "units si\natom_style sphere\natom_modify map array\nboundary p p p\n"
         "region box block -1e-4 1e-4 -1e-4 1e-4 -1e-4 1e-4\ncreate_box 1 box\n"
         "create_atoms 1 single 0 0 0\ncreate_atoms 1 single " + lammps_test::exact(kR1 + kR2 - 1e-8) + " 0 0\n"
         "set atom 1 diameter " + lammps_test::exact(2 * kR1) + "\nset atom 2 diameter " + lammps_test::exact(2 * kR2) +
         "\nset group all density 2650\n"
         "pair_style " + pair_style + "\npair_coeff * *\n"
         "neighbor " + lammps_test::exact(skin) + " bin\nneigh_modify delay 0 every 1 check yes\ncomm_modify vel yes\n"
         "compute pl all pair/local force\ncompute fs all reduce sum c_pl\nthermo_style custom step c_fs\n";
}

std::string header(const std::string& table, const std::string& pair_args, double skin) {
  return header_style("capillary/munsat " + table + " " + pair_args, skin);
}

struct Lib {
  munsat_table* table = nullptr;
  munsat_bridge* bridge = nullptr;
  Lib() {
    munsat_scene s{wet_test::kGamma, kTheta, wet_test::kUc, kR1, kR2, MUNSAT_CUBIC};
    EXPECT_EQ(munsat_table_open(wet_test::table_path().c_str(), &s, &table), MUNSAT_OK) << munsat_last_error();
    EXPECT_EQ(munsat_bridge_open(table, kR1, kR2, &bridge), MUNSAT_OK) << munsat_last_error();
  }
  ~Lib() {
    munsat_bridge_close(bridge);
    munsat_table_close(table);
  }
  double rupture() const {
    double d = 0;
    munsat_bridge_rupture_distance(bridge, &d);
    return d;
  }
  double force(double gap) const {
    double f = 0;
    EXPECT_EQ(munsat_bridge_force(bridge, gap, &f), MUNSAT_OK);
    return f;
  }
};

// F (N) of `munsat-tablegen query` at a gap (m): the C++ tool's own slice for this one pair.
double query_force(double gap) {
  const double ustar = wet_test::kUc * kR2 / wet_test::kGamma;
  const auto r = munsat::testing::run_cli(
      MUNSAT_TABLEGEN, "query --table " + wet_test::table_path() + " --r " + lammps_test::exact(kR2 / kR1) +
                           " --theta " + lammps_test::exact(kTheta) + " --ustar " + lammps_test::exact(ustar) +
                           " --gap " + lammps_test::exact(gap / kR2));
  EXPECT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  return 2.0 * kPi * wet_test::kGamma * kR2 * j.at("lookup").at("force").get<double>();
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

}  // namespace

TEST(LammpsPair, ForceEqualsLibraryAndQueryAndBridgeLifeCycle) {
  const Lib lib;
  const double d_rupt = lib.rupture();
  ASSERT_GT(d_rupt, 0.05 * kR2);
  // the sequence of positions of sphere 2 (sphere 1 at the origin) and whether a bridge acts
  struct Step {
    std::string label;
    double gap;
    bool bridge;
  };
  std::vector<Step> steps = {{"overlap", -1e-8, true}};
  for (double g : {0.1, 0.3, 0.5, 0.8, 0.95, 0.999}) steps.push_back({"gap", g * d_rupt, true});
  steps.push_back({"beyond_rupture", 1.001 * d_rupt, false});
  steps.push_back({"back_inside", 0.5 * d_rupt, false});  // no re-formation at a distance
  steps.push_back({"touch_again", -1e-9, true});
  steps.push_back({"gap_again", 0.5 * d_rupt, true});
  std::string in = header(wet_test::table_path(), "0.073 15 " + lammps_test::exact(wet_test::kUc), 2.0 * d_rupt);
  std::vector<double> gaps;
  for (const Step& s : steps) {
    const double x = kR1 + kR2 + s.gap;
    gaps.push_back(x - (kR1 + kR2));  // the gap LAMMPS computes: |x2 - x1| - (R1 + R2)
    in += "set atom 2 x " + lammps_test::exact(x) + "\nrun 0 post no\n";
    in += "print \"" + s.label + " $(fx[2]:%.17g) $(fx[1]:%.17g) $(c_fs:%.17g)\" append forces.txt screen no\n";
  }
  const auto dir = lammps_test::run_dir("pair_two_spheres");
  const auto res = lammps_test::run_lammps(dir, in, 1);
  ASSERT_EQ(res.exit_status, 0) << res.err << munsat::testing::slurp(dir / "log.lammps");
  std::ifstream out(dir / "forces.txt");
  double worst_lib = 0, worst_query = 0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    std::string label;
    double f2, f1, fs;
    ASSERT_TRUE(out >> label >> f2 >> f1 >> fs) << "line " << k;
    EXPECT_EQ(label, steps[k].label);
    EXPECT_EQ(f1, -f2) << label;  // Newton's third law, bitwise
    if (!steps[k].bridge) {
      EXPECT_EQ(f2, 0.0) << label;
      EXPECT_EQ(fs, 0.0) << label << ": single() must see no bridge";
      continue;
    }
    const double f_lib = lib.force(gaps[k]), f_query = query_force(gaps[k]);
    // sphere 2 lies on +x: the bridge pulls it towards -x
    EXPECT_LE(rel(-f2, f_lib), 1e-12) << label << " LAMMPS " << -f2 << " library " << f_lib;
    EXPECT_LE(rel(-f2, f_query), 1e-12) << label << " LAMMPS " << -f2 << " query " << f_query;
    EXPECT_LE(rel(-fs, f_lib), 1e-12) << label << " single() " << -fs << " library " << f_lib;
    worst_lib = std::max(worst_lib, rel(-f2, f_lib));
    worst_query = std::max(worst_query, rel(-f2, f_query));
  }
  std::printf("LAMMPS force vs C library: worst relative difference %.2e; vs munsat-tablegen query %.2e\n",
              worst_lib, worst_query);
}

// gran/hooke/history/capillary/munsat on two spheres at rest: overlapping, the Hookean spring
// k_n (R1 + R2 - |l|) plus the bridge at contact; apart, the bridge alone (the library's force);
// single() the same central force.
TEST(LammpsPair, OnePassStyleAddsTheHookeanContactToTheBridge) {
  const Lib lib;
  const double kn = 1250.0, d_rupt = lib.rupture();
  std::string in = header_style("gran/hooke/history/capillary/munsat " + lammps_test::exact(kn) + " NULL 2e6 NULL 0.5 1 " +
                                    wet_test::table_path() + " 0.073 15 " + lammps_test::exact(wet_test::kUc),
                                2.0 * d_rupt);
  const std::vector<double> gaps = {-1e-8, -2e-7, 0.3 * d_rupt, 0.9 * d_rupt};
  for (double g : gaps)
    in += "set atom 2 x " + lammps_test::exact(kR1 + kR2 + g) + "\nrun 0 post no\n"
          "print \"F $(fx[2]:%.17g) $(fx[1]:%.17g) $(c_fs:%.17g)\" append forces.txt screen no\n";
  const auto dir = lammps_test::run_dir("pair_one_pass");
  const auto res = lammps_test::run_lammps(dir, in, 1);
  ASSERT_EQ(res.exit_status, 0) << res.err << munsat::testing::slurp(dir / "log.lammps");
  const auto rows = lammps_test::keyed_rows(dir / "forces.txt")["F"];
  ASSERT_EQ(rows.size(), gaps.size());
  for (std::size_t k = 0; k < gaps.size(); ++k) {
    const double gap = (kR1 + kR2 + gaps[k]) - (kR1 + kR2);  // as LAMMPS computes it
    const double expect = (gap < 0 ? -kn * gap : 0.0) - lib.force(gap);  // on sphere 2, along +x
    EXPECT_EQ(rows[k][1], -rows[k][0]) << "gap " << gap;
    EXPECT_LE(rel(rows[k][0], expect), 1e-12) << "gap " << gap << ": LAMMPS " << rows[k][0] << " expected " << expect;
    EXPECT_LE(rel(rows[k][2], expect), 1e-12) << "single() at gap " << gap;
  }
}

TEST(LammpsPair, BadInputStopsWithAMessage) {
  struct Case {
    std::string pair_args, table, expect;
    double skin;
  };
  const std::string t = wet_test::table_path();
  const std::vector<Case> cases = {
      {"0.073 15 116800", "/nonexistent/table.h5", "does not exist", 1e-5},
      {"-0.073 15 116800", t, "GAMMA = -0.073", 1e-5},
      {"0.073 95 116800", t, "THETA_DEG = 95", 1e-5},
      {"0.073 15 0", t, "U_C = 0", 1e-5},
      {"0.073 15 1e9", t, "u*", 1e-5},             // u* = u_c R2/gamma beyond the table
      {"0.073 15 116800", t, "neighbor skin", 1e-7},  // skin below the rupture distance
      {"0.073 15 v_nothere", t, "variable nothere", 1e-5},
  };
  // the one-pass style: the contact law's arguments, then capillary/munsat's
  const std::vector<std::pair<std::string, std::string>> one_pass = {
      {"-1 NULL 0 NULL 0.5 1", "KN = -1"},
      {"1250 NULL 0 NULL -0.5 1", "XMU = -0.5"},
      {"1250 NULL 0 NULL 0.5 2", "DAMPFLAG = 2"},
      {"1250 NULL 0 NULL 0.5", "expected KN KT GAMMAN GAMMAT XMU DAMPFLAG"},
  };
  for (const auto& [args, expect] : one_pass) {
    const auto dir = lammps_test::run_dir("pair_bad_input");
    const auto res = lammps_test::run_lammps(
        dir, header_style("gran/hooke/history/capillary/munsat " + args + " " + t + " 0.073 15 116800", 1e-5) + "run 0\n", 1);
    const std::string log = munsat::testing::slurp(dir / "log.lammps") + res.err + res.out;
    EXPECT_NE(res.exit_status, 0) << args;
    EXPECT_NE(log.find(expect), std::string::npos) << "expected '" << expect << "' in:\n" << log;
  }
  for (const Case& c : cases) {
    const auto dir = lammps_test::run_dir("pair_bad_input");
    const auto res = lammps_test::run_lammps(dir, header(c.table, c.pair_args, c.skin) + "run 0\n", 1);
    const std::string log = munsat::testing::slurp(dir / "log.lammps") + res.err + res.out;
    EXPECT_NE(res.exit_status, 0) << c.pair_args;
    EXPECT_NE(log.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in:\n" << log;
  }
}
