#pragma once
// Shared by lammps/tests: running lmp_munsat on an input (optionally under mpirun) in a fresh
// directory, and reading what it printed.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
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

}  // namespace lammps_test
