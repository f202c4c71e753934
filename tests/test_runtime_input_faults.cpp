// munsat-run under hostile input: non-finite numbers, malformed packing files, particle counts the
// machine cannot hold, bad command lines and unwritable output directories. Each is refused before
// the run starts, naming the key (or file:line), with exit status 2 and no output file written.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/cli_runner.hpp"

namespace fs = std::filesystem;
using munsat::testing::CliResult;

namespace {

const std::string kExe = std::string(MUNSAT_BINARY_DIR) + "/runtime/munsat-run";

fs::path dir() {
  static const fs::path d = fs::temp_directory_path() / ("munsat_test_runtime_input_faults_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

std::string file(const std::string& name, const std::string& text) {
  const std::string p = (dir() / name).string();
  std::ofstream(p) << text;
  return p;
}

CliResult run(const std::string& args) { return munsat::testing::run_cli("cd " + dir().string() + " && " + kExe, args); }

// Two spheres listed explicitly, one stabilize stage.
std::string positions_scene(const std::string& positions, const std::string& cell) {
  return "[particles]\npositions = " + positions + "\n[cell]\nsize = " + cell +
         "\n[output]\ndir = \"out_positions\"\n[[stage]]\ntype = \"stabilize\"\nmax_steps = 10\n";
}

void expect_refused(const CliResult& r, const std::string& needle) {
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "expected \"" << needle << "\" in: " << r.err;
}

const std::string kPacking = "[particles]\nfile = \"PACK\"\n[output]\ndir = \"out_packing\"\n[[stage]]\ntype = \"stabilize\"\nmax_steps = 10\n";

std::string packing_scene(const std::string& name, const std::string& packing_text) {
  const std::string pack = file(name + ".txt", packing_text);
  std::string s = kPacking;
  s.replace(s.find("PACK"), 4, pack);
  return file(name + ".toml", s);
}

const std::string kCell = "1e-3 0 0 0 1e-3 0 0 0 1e-3\n";

}  // namespace

TEST(RuntimeInputFaults, NonFiniteNumbersAreRefusedNamingTheKey) {
  expect_refused(run(file("nan_pos.toml", positions_scene("[[1e-4, 1e-4, 1e-4, 5e-5], [5e-4, nan, 5e-4, 5e-5]]",
                                                                "[1e-3, 1e-3, 1e-3]"))),
                 "invalid particles.positions[1]");
  expect_refused(run(file("inf_pos.toml", positions_scene("[[1e-4, 1e-4, inf, 5e-5], [5e-4, 5e-4, 5e-4, 5e-5]]",
                                                                "[1e-3, 1e-3, 1e-3]"))),
                 "invalid particles.positions[0]");
  expect_refused(run(file("inf_cell.toml", positions_scene("[[1e-4, 1e-4, 1e-4, 5e-5], [5e-4, 5e-4, 5e-4, 5e-5]]",
                                                                 "[inf, 1e-3, 1e-3]"))),
                 "invalid cell.size");
  expect_refused(run("--set material.young=nan --stop-after 1"), "invalid material.young = nan");
  expect_refused(run("--set integrator.dt=inf --stop-after 1"), "invalid integrator.dt = inf");
  EXPECT_FALSE(fs::exists(dir() / "out_positions" / "timeseries.csv"));
}

TEST(RuntimeInputFaults, PackingFilesAreParsedStrictly) {
  const std::string header = "# munsat-run packing\n";
  // A bad sphere line: named by file:line, nothing loaded.
  const std::string bad = packing_scene("bad_line", header + kCell + "1e-4 1e-4 1e-4 5e-5\n5e-4 5e-4 x 5e-5\n");
  expect_refused(run(bad), "bad_line.txt:4: expected a sphere 'x y z r'");
  expect_refused(run(packing_scene("short_line", header + kCell + "1e-4 1e-4 1e-4\n")),
                 "short_line.txt:3: expected a sphere 'x y z r' (4 numbers, m)");
  expect_refused(run(packing_scene("nan_line", header + kCell + "1e-4 nan 1e-4 5e-5\n")),
                 "nan_line.txt:3: non-finite value nan");
  expect_refused(run(packing_scene("neg_radius", header + kCell + "1e-4 1e-4 1e-4 -5e-5\n")),
                 "neg_radius.txt:3: radius -5e-05 must be > 0");
  // A negative cell entry is named as such (not as a missing cell.size).
  const CliResult neg = run(packing_scene("neg_cell", header + "1e-3 0 0 0 -1e-3 0 0 0 1e-3\n1e-4 1e-4 1e-4 5e-5\n"));
  expect_refused(neg, "neg_cell.txt:2: cell matrix diagonal entry H11 = -0.001");
  EXPECT_EQ(neg.err.find("(missing)"), std::string::npos) << neg.err;
  expect_refused(run(packing_scene("short_cell", header + "1e-3 0 0 0 1e-3 0\n1e-4 1e-4 1e-4 5e-5\n")),
                 "short_cell.txt:2: expected the cell matrix H: 9 numbers");
  // A good file with blank lines and comments loads (the run then takes its 10 steps).
  const CliResult ok = run(packing_scene("good", header + kCell + "\n1e-4 1e-4 1e-4 5e-5\n# two\n5e-4 5e-4 5e-4 5e-5\n") +
                           " --quiet");
  EXPECT_EQ(ok.exit_status, 0) << ok.err;
}

TEST(RuntimeInputFaults, ParticleCountsTheMachineCannotHoldAreRefused) {
  const CliResult r = run("--set particles.count=100000000 --quiet");
  expect_refused(r, "invalid particles.count = 100000000");
  EXPECT_NE(r.err.find("needs about"), std::string::npos) << r.err;
  const CliResult limited = munsat::testing::run_cli("cd " + dir().string() + " && MUNSAT_MEMORY_LIMIT_BYTES=1000000 " + kExe,
                                                     "--set particles.count=1000 --stop-after 1 --quiet");
  expect_refused(limited, "a run of 1000 particles needs about 0.00205 GB of memory, and 0.001 GB are available");
}

TEST(RuntimeInputFaults, CommandLineValuesAreChecked) {
  expect_refused(run("--stop-after -5"), "--stop-after");
  expect_refused(run("--threads -1"), "--threads");
  expect_refused(run("--threads 0"), "--threads");
  const CliResult q = run("--checkpoint --quiet --stop-after 1");
  expect_refused(q, "expected a file name, got an option (--quiet)");
  EXPECT_FALSE(fs::exists(dir() / "--quiet"));
  expect_refused(run("--export-packing --quiet --stop-after 1"), "expected a file name");
  expect_refused(run("--resume -q"), "expected a file name");
  expect_refused(run("--no-such-option"), "--no-such-option");
  EXPECT_EQ(run("--help").exit_status, 0);
}

TEST(RuntimeInputFaults, UnwritableOutputDirNamesTheKey) {
  expect_refused(run("--set output.dir=\\\"/proc/version/out\\\" --stop-after 1 --quiet"), "invalid output.dir = /proc/version/out");
  const fs::path ro = dir() / "read_only";
  fs::create_directories(ro);
  if (::mount("tmpfs", ro.c_str(), "tmpfs", MS_RDONLY, "size=65536") != 0) GTEST_SKIP() << "cannot mount a read-only tmpfs here";
  const CliResult r = run("--set output.dir=\\\"" + ro.string() + "\\\" --stop-after 1 --quiet");
  ::umount2(ro.c_str(), MNT_DETACH);
  expect_refused(r, "invalid output.dir = " + ro.string() + ": a writable directory: Read-only file system");
}
