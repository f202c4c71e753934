// A dense wet packing sheared along R = 1 of Eq. 6 in LAMMPS, with a table at the default table's
// resolution:
//  * Eq. 4 = Eq. 5: compute capillary/munsat's capillary stress from the microstructure tensors
//    (Eq. 4) equals the one from the bridge forces with the bridges' own lengths (Eq. 5) to 1e-6
//    relative (Frobenius) at every output step. The identity is exact per bridge; what is left is
//    the lookup's interpolation error, ~1e-7 at contact at the default resolution
//    (tests/test_lookup_accuracy.cpp bounds it against direct solves; a coarser table misses 1e-6).
//    The definition is munsat-run's rel_eq4_eq5: ||Eq. 4 - Eq. 5||_F / ||Eq. 5||_F, Eq. 5 with
//    |l| = R1 + R2 + max(D, 0).
//  * One pass equals two: gran/hooke/history/capillary/munsat gives the forces, torques, bridges
//    and stresses of gran/hooke/history and capillary/munsat under hybrid/overlay, on 1 rank and on
//    2 ranks with newton off (the tangential history seen from both partners).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "lammps/tests/lammps_test_support.hpp"
#include "tests/default_grid_box.hpp"

namespace {

namespace fs = std::filesystem;
constexpr double kGamma = 0.073, kRmean = 12.5e-6;
constexpr double kUc = 20.0 * kGamma / kRmean;  // u* = 20 at the mean radius: 116800 Pa

// The table: the default grid's theta nodes 0..5 (0-12 deg), u* nodes 8..14 (9-47), r nodes 0..5
// (1-2.78): every 6-node stencil of theta = 0, u* in [19, 21], r in [1, 1.04] lies inside, so the
// lookup is that of the full default table.
std::string dense_table() { return default_grid::box_table_file(8, 7, 0, 6, 0, 6); }

// 500 spheres on an fcc lattice of nearest distance 2 R_mean, radii R_mean (1 +- 2 %) by atom id:
// about half the neighbour pairs overlap (by up to 2 % of R), the rest are apart (no bridge yet).
void write_packing(const fs::path& file) {
  lammps_test::write_fcc_data(file, 5, 2.0 * kRmean * std::sqrt(2.0),
                              [](int id) { return 2.0 * kRmean * (1 + 0.02 * std::sin(12.9898 * id)); }, false);
}

struct DenseRun {
  std::vector<std::vector<double>> stress;                     // S rows: step, c_cap[1..23], c_ppair[1..6]
  std::map<int, std::vector<std::vector<double>>> atoms;       // step -> rows id fx fy fz tqx tqy tqz
  int neighbor_builds = 0;
};

// Linear contacts (k_n = E R_mean, E = 1e8 Pa; k_t = k_n/4, friction 30 deg, normal damping 0.1 of
// critical, tangential half that) and bridges, as two styles under hybrid/overlay or in one pass;
// R = 1 of Eq. 6 at a true strain rate of 200 1/s on x: the overlapping pairs push apart, bridges
// stretch to gaps and some break, new contacts make new bridges. Output every `every` steps.
DenseRun run_dense(const std::string& tag, bool one_pass, int ranks, const std::string& newton, int steps, int every,
                   bool dump, double skin = 2e-6) {
  const std::string table = dense_table();
  const auto dir = lammps_test::run_dir("dense_" + tag);
  write_packing(dir / "packing.data");
  std::string fmt;
  for (int k = 1; k <= 23; ++k) fmt += " $(c_cap[" + std::to_string(k) + "]:%.17g)";
  for (int k = 1; k <= 6; ++k) fmt += " $(c_ppair[" + std::to_string(k) + "]:%.17g)";
  const std::string hooke = "1250 312.5 2e6 NULL 0.577 1";
  const std::string capillary = table + " " + lammps_test::exact(kGamma) + " 0 " + lammps_test::exact(kUc);
  const std::string pair = one_pass ? "pair_style gran/hooke/history/capillary/munsat " + hooke + " " + capillary +
                                          "\npair_coeff * *\n"
                                    : "pair_style hybrid/overlay gran/hooke/history " + hooke + " capillary/munsat " +
                                          capillary + "\npair_coeff * * gran/hooke/history\npair_coeff * * capillary/munsat\n";
  std::string in = "units si\natom_style sphere\natom_modify map array\nboundary p p p\nnewton " + newton +
                   "\ncomm_modify vel yes\nread_data packing.data\n" + pair +
                   "neighbor " + lammps_test::exact(skin) + " bin\nneigh_modify delay 0 every 1 check yes\n"
                   "fix integ all nve/sphere\nfix strain all deform 1 x trate -200 y trate 100 z trate 100 remap x\n"
                   "timestep 1.5e-8\ncompute cap all capillary/munsat\ncompute ppair all pressure NULL pair\n"
                   "fix out all print " + std::to_string(every) + " \"S $(step)" + fmt + "\" file stress.txt screen no\n";
  if (dump)
    in += "dump f all custom " + std::to_string(every) + " forces.*.txt id fx fy fz tqx tqy tqz\n"
          "dump_modify f sort id format float %.17g\n";
  in += "thermo 100\nrun " + std::to_string(steps) + "\n";
  const auto res = lammps_test::run_lammps(dir, in, ranks);
  const std::string log = munsat::testing::slurp(dir / "log.lammps");
  EXPECT_EQ(res.exit_status, 0) << res.err << log;
  DenseRun r;
  r.stress = lammps_test::keyed_rows(dir / "stress.txt")["S"];
  if (dump)
    for (int step = 0; step <= steps; step += every) {
      std::ifstream f(dir / ("forces." + std::to_string(step) + ".txt"));
      std::string line;
      for (int k = 0; k < 9 && std::getline(f, line); ++k) {
      }  // the dump's header
      std::vector<double> row(7);
      while (f >> row[0] >> row[1] >> row[2] >> row[3] >> row[4] >> row[5] >> row[6]) r.atoms[step].push_back(row);
    }
  const auto p = log.find("Neighbor list builds = ");
  if (p != std::string::npos) r.neighbor_builds = std::stoi(log.substr(p + 23));
  return r;
}

using lammps_test::frobenius6;

}  // namespace

TEST(LammpsDense, Eq4EqualsEq5To1e6AtTheDefaultResolution) {
  constexpr int kSteps = 400, kEvery = 50;
  for (const bool one_pass : {false, true}) {
    const DenseRun r = run_dense(one_pass ? "identity_one_pass" : "identity", one_pass, 1, "on", kSteps, kEvery, false);
    ASSERT_EQ(r.stress.size(), std::size_t(kSteps / kEvery + 1));
    double worst = 0;
    for (const auto& s : r.stress) {
      ASSERT_EQ(s.size(), 30u);
      EXPECT_GT(s[1], 400.0) << "bridges at step " << s[0];
      EXPECT_LT(s[5] + s[6] + s[7], 0.0) << "bridges pull: a tensile (negative) capillary stress";
      EXPECT_LE(s[23], 1e-6) << "Eq. 4 vs Eq. 5 at step " << s[0] << (one_pass ? " (one pass)" : "");
      worst = std::max(worst, s[23]);
    }
    // bridges broke and formed along the path: more than one bridge population was measured
    EXPECT_NE(r.stress.front()[1], r.stress.back()[1]);
    std::printf("Eq. 4 vs Eq. 5 in LAMMPS (%s): %g bridges at step 0, %g at step %d; worst relative difference %.3g\n",
                one_pass ? "one pass" : "hybrid/overlay", r.stress.front()[1], r.stress.back()[1], kSteps, worst);
  }
}

// The two forces of a pair are added before they reach the atoms in one pass, after all contacts
// in two: the sums differ by rounding (4e-16 of the largest force at step 0), a difference fed
// back every step through the motion (1e-13 after 10 steps, 5e-12 after 60 here; a 1-ulp nudge of
// the positions makes as much). So the comparison runs over the first 20 steps from a packing
// whose contacts and bridges exist at step 0: tangential springs build up, pairs separate, bridges
// stretch and break, the lists are rebuilt (skin just above the largest rupture distance).
TEST(LammpsDense, OnePassEqualsHybridOverlay) {
  constexpr int kSteps = 20, kEvery = 5;
  constexpr double kSkin = 0.8e-6;
  const DenseRun ref = run_dense("two_pass", false, 1, "on", kSteps, kEvery, true, kSkin);
  ASSERT_EQ(ref.stress.size(), std::size_t(kSteps / kEvery + 1));
  EXPECT_GT(ref.neighbor_builds, 0);
  struct Variant {
    int ranks;
    std::string newton;
  };
  for (const Variant& v : {Variant{1, "on"}, Variant{2, "off"}}) {
    const std::string what = std::to_string(v.ranks) + " rank(s) newton " + v.newton;
    const DenseRun one =
        run_dense("one_pass_np" + std::to_string(v.ranks), true, v.ranks, v.newton, kSteps, kEvery, true, kSkin);
    EXPECT_EQ(one.neighbor_builds, ref.neighbor_builds) << what;
    double worst_f = 0, worst_t = 0, worst_stress = 0;
    for (int step = 0; step <= kSteps; step += kEvery) {
      const auto& a = ref.atoms.at(step);
      const auto& b = one.atoms.at(step);
      ASSERT_EQ(a.size(), 500u);
      ASSERT_EQ(b.size(), a.size()) << what << " step " << step;
      double fmax = 0, tmax = 0, df = 0, dt = 0;
      for (std::size_t k = 0; k < a.size(); ++k)
        for (int c = 1; c <= 3; ++c) {
          fmax = std::max(fmax, std::abs(a[k][c]));
          tmax = std::max(tmax, std::abs(a[k][c + 3]));
          df = std::max(df, std::abs(a[k][c] - b[k][c]));
          dt = std::max(dt, std::abs(a[k][c + 3] - b[k][c + 3]));
        }
      ASSERT_GT(fmax, 0.0);
      if (step > 0) {
        ASSERT_GT(tmax, 0.0) << "the tangential springs act";
      }
      EXPECT_LE(df, 1e-12 * fmax) << "forces at step " << step << ", " << what;
      EXPECT_LE(dt, 1e-12 * tmax) << "torques at step " << step << ", " << what;
      worst_f = std::max(worst_f, df / fmax);
      if (tmax > 0) worst_t = std::max(worst_t, dt / tmax);
    }
    for (std::size_t k = 0; k < ref.stress.size(); ++k) {
      const auto& a = ref.stress[k];
      const auto& b = one.stress[k];
      ASSERT_EQ(a[0], b[0]);
      EXPECT_EQ(a[1], b[1]) << "bridge count at step " << a[0] << ", " << what;
      for (int k0 : {5, 11, 17, 24}) {  // Eq. 5 (real and bridge lengths), Eq. 4, the whole pair stress
        const double n = frobenius6(a, k0);
        ASSERT_GT(n, 0.0);
        const double rel = frobenius6(a, k0, &b) / n;
        worst_stress = std::max(worst_stress, rel);
        EXPECT_LE(rel, 1e-12) << "tensor at column " << k0 << ", step " << a[0] << ", " << what;
      }
    }
    std::printf("one pass vs hybrid/overlay, %s: %d neighbour builds, %g -> %g bridges; forces within %.2e of the "
                "largest, torques %.2e, stresses %.2e (relative, Frobenius)\n",
                what.c_str(), one.neighbor_builds, one.stress.front()[1], one.stress.back()[1], worst_f, worst_t,
                worst_stress);
  }
}
