// A wet packing under a strain path of Eq. 6 (fix deform, atoms migrating between ranks, bridges
// forming and breaking, u_c changed between two runs): 1, 2 and 4 MPI ranks (newton on) and
// 2 ranks with newton off give the same forces and the same Eq. 4 and Eq. 5 capillary stresses;
// Eq. 4 equals Eq. 5 per output step.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "lammps/tests/lammps_test_support.hpp"
#include "tests/wet_test_support.hpp"

namespace {

namespace fs = std::filesystem;
constexpr int kSteps = 300, kEvery = 25;

// 864 spheres of an fcc lattice 4 % apart (radii 12-13 um and velocities of ~1 m/s by atom id), a
// lattice plane on every subdomain boundary of 2 and 4 ranks so that atoms migrate at once.
void write_packing(const fs::path& file) {
  lammps_test::write_fcc_data(file, 6, 2.5e-5 * 1.04 * std::sqrt(2.0),
                              [](int id) { return 2.5e-5 * (1 + 0.04 * std::sin(12.9898 * id)); }, true);
}

// Linear contacts (k_n = E R, E = 1e8 Pa, k_t = k_n/4, friction 30 deg) under the bridges; strain
// path R = 1 of Eq. 6 (true strain rate -100/s on x, 50/s on y and z); u_c doubles for the second
// half (the scene is reloaded, bridges beyond their new rupture distance break).
std::string packing_input(const fs::path& data, const std::string& newton) {
  std::string fmt_cap, fmt_cont;
  for (int k = 1; k <= 23; ++k) fmt_cap += " $(c_cap[" + std::to_string(k) + "]:%.17g)";
  for (int k = 1; k <= 6; ++k) fmt_cont += " $(c_pcont[" + std::to_string(k) + "]:%.17g)";
  return "units si\natom_style sphere\natom_modify map array\nboundary p p p\nnewton " + newton +
         "\ncomm_modify vel yes\nread_data " + data.string() + "\n"
         "variable uc equal " + lammps_test::exact(wet_test::kUc) + "\n"
         "pair_style hybrid/overlay gran/hooke/history 1250 312.5 0 0 0.577 1 capillary/munsat " +
         wet_test::table_path() + " 0.073 10 v_uc\n"
         "pair_coeff * * gran/hooke/history\npair_coeff * * capillary/munsat\n"
         "neighbor 3e-6 bin\nneigh_modify delay 0 every 1 check yes\n"
         "fix integ all nve/sphere\nfix strain all deform 1 x trate -100 y trate 50 z trate 50 remap x\n"
         "timestep 1.5e-8\n"
         "compute cap all capillary/munsat\ncompute pcont all pressure NULL pair/hybrid gran/hooke/history\n"
         "fix out all print " + std::to_string(kEvery) + " \"S $(step)" + fmt_cap + fmt_cont +
         "\" file stress.txt screen no\n"
         "dump f all custom " + std::to_string(kSteps / 2) + " forces.*.txt id proc x y z fx fy fz\n"
         "dump_modify f sort id format float %.17g\n"
         "thermo 50\nrun " + std::to_string(kSteps / 2) + "\n"
         "variable uc equal " + lammps_test::exact(2 * wet_test::kUc) + "\n"
         "run " + std::to_string(kSteps / 2) + "\n";
}

struct LammpsRun {
  std::vector<std::vector<double>> stress;                // the S rows: step, c_cap[1..23], c_pcont[1..6]
  mutable std::map<int, std::vector<std::vector<double>>> atoms;  // step -> rows id proc x y z fx fy fz
  std::vector<int> neighbor_builds;                       // per run
};

LammpsRun run(const fs::path& data, int ranks, const std::string& newton) {
  const auto dir = lammps_test::run_dir("mpi_np" + std::to_string(ranks) + "_newton_" + newton);
  const auto res = lammps_test::run_lammps(dir, packing_input(data, newton), ranks);
  const std::string log = munsat::testing::slurp(dir / "log.lammps");
  EXPECT_EQ(res.exit_status, 0) << res.err << log;
  LammpsRun r;
  r.stress = lammps_test::keyed_rows(dir / "stress.txt")["S"];
  for (int step : {0, kSteps / 2, kSteps}) {
    std::ifstream in(dir / ("forces." + std::to_string(step) + ".txt"));
    std::string line;
    for (int k = 0; k < 9 && std::getline(in, line); ++k) {
    }  // the dump's header
    std::vector<double> row(8);
    while (in >> row[0] >> row[1] >> row[2] >> row[3] >> row[4] >> row[5] >> row[6] >> row[7]) r.atoms[step].push_back(row);
  }
  for (auto p = log.find("Neighbor list builds = "); p != std::string::npos; p = log.find("Neighbor list builds = ", p + 1))
    r.neighbor_builds.push_back(std::stoi(log.substr(p + 23)));
  return r;
}

using lammps_test::frobenius6;

}  // namespace

TEST(LammpsMpi, RanksAndNewtonGiveTheSameForcesAndStresses) {
  const fs::path data = lammps_test::run_dir("mpi_packing") / "packing.data";
  write_packing(data);
  const LammpsRun ref = run(data, 1, "on");
  ASSERT_EQ(ref.stress.size(), std::size_t(kSteps / kEvery + 2));  // steps 0..300, and 150 again at the second set-up
  ASSERT_EQ(ref.atoms[kSteps].size(), 864u);
  ASSERT_EQ(ref.neighbor_builds.size(), 2u);
  EXPECT_GT(ref.neighbor_builds[0], 0);
  EXPECT_GT(ref.neighbor_builds[1], 0);
  // a wet packing: bridges at every output step after the first contacts, and fewer after u_c doubled
  const auto& first_half_end = ref.stress[kSteps / kEvery / 2];
  const auto& last = ref.stress.back();
  EXPECT_GT(first_half_end[1], 500.0);
  EXPECT_GT(last[1], 500.0);
  EXPECT_EQ(first_half_end[4], wet_test::kUc);
  EXPECT_EQ(last[4], 2 * wet_test::kUc);
  // Eq. 4 = Eq. 5 per output step, within the interpolation error of the small test table (its
  // coarse u*, r and gap grid; the default table is finer): the bound munsat-run checks, the
  // default table's spec bound on V* (WetCoupling::check_tolerance)
  double worst_identity = 0;
  for (const auto& s : ref.stress) {
    if (s[1] == 0) continue;
    worst_identity = std::max(worst_identity, s[23]);
    EXPECT_LT(s[5] + s[6] + s[7], 0.0) << "bridges pull: a tensile (negative) capillary stress";
  }
  EXPECT_LE(worst_identity, 1e-3);
  std::printf("1 rank: %d + %d neighbour builds; %g bridges at the end; worst Eq. 4 vs Eq. 5 relative difference %.3g\n",
              ref.neighbor_builds[0], ref.neighbor_builds[1], last[1], worst_identity);

  struct Variant {
    int ranks;
    std::string newton;
  };
  for (const Variant& v : {Variant{2, "on"}, Variant{4, "on"}, Variant{2, "off"}}) {
    const LammpsRun other = run(data, v.ranks, v.newton);
    ASSERT_EQ(other.stress.size(), ref.stress.size());
    ASSERT_EQ(other.atoms[kSteps].size(), ref.atoms[kSteps].size());
    // atoms changed rank during the runs
    int migrated = 0;
    for (std::size_t a = 0; a < other.atoms[kSteps].size(); ++a) migrated += other.atoms[0][a][1] != other.atoms[kSteps][a][1];
    EXPECT_GT(migrated, 20) << v.ranks << " ranks";
    double worst_force = 0, fmax = 0, worst_stress = 0;
    for (int step : {kSteps / 2, kSteps}) {
      for (std::size_t a = 0; a < ref.atoms[step].size(); ++a)
        for (int c = 5; c < 8; ++c) {
          fmax = std::max(fmax, std::abs(ref.atoms[step][a][c]));
          worst_force = std::max(worst_force, std::abs(ref.atoms[step][a][c] - other.atoms[step][a][c]));
        }
    }
    for (std::size_t k = 0; k < ref.stress.size(); ++k) {
      const auto& a = ref.stress[k];
      const auto& b = other.stress[k];
      ASSERT_EQ(a[0], b[0]);
      EXPECT_EQ(a[1], b[1]) << "bridge count at step " << a[0];
      EXPECT_LE(std::abs(a[2] - b[2]), 1e-10 * std::abs(a[2])) << "water volume at step " << a[0];
      // Eq. 5 (real and bridge branch lengths), Eq. 4, the contact stress
      for (int k0 : {5, 11, 17, 24}) {
        const double n = frobenius6(a, k0);
        if (n == 0) continue;
        const double rel = frobenius6(a, k0, &b) / n;
        worst_stress = std::max(worst_stress, rel);
        EXPECT_LE(rel, 1e-10) << "tensor at column " << k0 << ", step " << a[0] << ", " << v.ranks << " ranks newton " << v.newton;
      }
    }
    EXPECT_LE(worst_force, 1e-10 * fmax) << v.ranks << " ranks newton " << v.newton;
    std::printf("%d ranks, newton %s: %d atoms migrated; forces within %.2e of the largest, stresses within %.2e "
                "(relative, Frobenius) of 1 rank\n",
                v.ranks, v.newton.c_str(), migrated, worst_force / fmax, worst_stress);
  }
}
