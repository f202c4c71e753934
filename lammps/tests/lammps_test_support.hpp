#pragma once
// Shared by lammps/tests: running lmp_munsat on an input (optionally under mpirun) in a fresh
// directory, and reading what it printed.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_runner.hpp"
#include "tests/test_files.hpp"

namespace lammps_test {

namespace fs = std::filesystem;

// A fresh directory under the build tree for one run.
inline fs::path run_dir(const std::string& name) {
  const fs::path d = fs::path(MUNSAT_BINARY_DIR) / "lammps_test_runs" / (name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Writes INPUT into DIR/in.lmp and runs lmp_munsat there on `ranks` MPI ranks (1: without
// mpirun, as an MPI singleton).
inline munsat::testing::CliResult run_lammps(const fs::path& dir, const std::string& input, int ranks) {
  std::ofstream(dir / "in.lmp") << input;
  const std::string launcher =
      ranks == 1 ? std::string()
                 : std::string(MUNSAT_MPIEXEC) + " --allow-run-as-root --oversubscribe -np " + std::to_string(ranks) + " ";
  const std::string cmd = "cd " + dir.string() + " && OMP_NUM_THREADS=1 " + launcher + MUNSAT_LMP;
  return munsat::testing::run_cli(cmd, "-in in.lmp -log log.lammps -screen none");
}

// Lines "KEY v1 v2 ..." of a file, as numbers, by key (later lines append).
inline std::map<std::string, std::vector<std::vector<double>>> keyed_rows(const fs::path& file) {
  std::map<std::string, std::vector<std::vector<double>>> rows;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key)) continue;
    std::vector<double> v;
    std::string tok;
    while (ls >> tok) {
      try {
        v.push_back(std::stod(tok));
      } catch (...) {
        break;
      }
    }
    rows[key].push_back(v);
  }
  return rows;
}

// "%.17g" of x: the LAMMPS input gets every number exactly.
inline std::string exact(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// A LAMMPS data file (atom_style sphere, density 2650 kg/m^3) of an fcc lattice of n^3 cells of
// edge a (m) in a periodic cube, the diameter of atom `id` (from 1) by diameter(id); with
// `velocities`, the velocity (sin 7.1 id, cos 3.3 id, sin(5.7 id + 1)) m/s. A data file, so that
// atom ids do not depend on the rank count (create_atoms numbers by rank).
inline void write_fcc_data(const fs::path& file, int n, double a, const std::function<double(int)>& diameter,
                           bool velocities) {
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::ofstream f(file);
  f << "fcc wet packing\n\n" << 4 * n * n * n << " atoms\n1 atom types\n\n";
  for (const char* ax : {"x", "y", "z"}) f << "0 " << exact(n * a) << " " << ax << "lo " << ax << "hi\n";
  f << "\nAtoms # sphere\n\n";
  int id = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const auto& b : basis) {
          ++id;
          f << id << " 1 " << exact(diameter(id)) << " 2650 " << exact((i + b[0]) * a) << " " << exact((j + b[1]) * a)
            << " " << exact((k + b[2]) * a) << "\n";
        }
  if (!velocities) return;
  f << "\nVelocities\n\n";
  for (int q = 1; q <= id; ++q)
    f << q << " " << exact(std::sin(7.1 * q)) << " " << exact(std::cos(3.3 * q)) << " " << exact(std::sin(5.7 * q + 1))
      << " 0 0 0\n";
}

// Frobenius norm of the symmetric tensor (xx yy zz xy xz yz) at s[k0..k0+5], of a - b if b given.
inline double frobenius6(const std::vector<double>& a, int k0, const std::vector<double>* b = nullptr) {
  double q = 0;
  for (int k = 0; k < 6; ++k) {
    const double v = a[k0 + k] - (b ? (*b)[k0 + k] : 0.0);
    q += (k < 3 ? 1.0 : 2.0) * v * v;
  }
  return std::sqrt(q);
}

}  // namespace lammps_test
