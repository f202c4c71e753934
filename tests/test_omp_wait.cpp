// munsat-run's OpenMP wait policy (runtime/omp_wait.hpp): with neither OMP_WAIT_POLICY nor
// GOMP_SPINCOUNT set it re-executes itself with a bounded spin, as the same process (pid, output,
// exit status, signals); a user's setting is kept.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "runtime/omp_wait.hpp"
#include "tests/cli_runner.hpp"

namespace fs = std::filesystem;
using munsat::testing::CliResult;
using munsat::testing::run_cli;

namespace {

const std::string kRun = std::string(MUNSAT_BINARY_DIR) + "/runtime/munsat-run";
// The test suite runs with OMP_WAIT_POLICY=passive; each case chooses its own environment.
const std::string kNoWait = "env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT -u " + std::string(munsat::runtime::kGuard) + " ";

fs::path dir() {
  static const fs::path d = fs::temp_directory_path() / ("munsat_test_omp_wait_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

std::string cd() { return "cd " + dir().string() + " && "; }

// A small dry scene (no table to build): 30 spheres generated and compacted for 20 steps.
std::string scene() {
  const fs::path f = dir() / "dry.toml";
  std::ofstream(f) << "[particles]\ncount = 30\n[output]\ncheckpoint = \"\"\ncsv = \"\"\n"
                      "[[stage]]\ntype = \"generate\"\nporosity = 0.75\n"
                      "[[stage]]\ntype = \"compact\"\nmax_steps = 20\n";
  return f.string();
}

const std::string kShortRun = scene() + " --threads 2";

}  // namespace

TEST(OmpWait, DefaultIsTheBoundedSpin) {
  const CliResult r = run_cli(cd() + kNoWait + kRun, kShortRun);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.out.find(std::string("GOMP_SPINCOUNT=") + munsat::runtime::kSpinCount + " (munsat-run's default)"),
            std::string::npos)
      << r.out;
}

TEST(OmpWait, UserSettingsAreKept) {
  const CliResult passive = run_cli(cd() + kNoWait + "OMP_WAIT_POLICY=passive " + kRun, kShortRun);
  ASSERT_EQ(passive.exit_status, 0) << passive.err;
  EXPECT_NE(passive.out.find("thread(s), OMP_WAIT_POLICY=passive,"), std::string::npos) << passive.out;
  const CliResult spin = run_cli(cd() + kNoWait + "GOMP_SPINCOUNT=500 " + kRun, kShortRun);
  ASSERT_EQ(spin.exit_status, 0) << spin.err;
  EXPECT_NE(spin.out.find("thread(s), GOMP_SPINCOUNT=500,"), std::string::npos) << spin.out;
  // a guard left in the environment does not loop and does not claim the default
  const CliResult guard = run_cli(cd() + kNoWait + munsat::runtime::kGuard + "=1 " + kRun, kShortRun);
  ASSERT_EQ(guard.exit_status, 0) << guard.err;
  EXPECT_NE(guard.out.find("thread(s), libgomp's default wait,"), std::string::npos) << guard.out;
}

// The same output and exit status with and without the re-execution: success, bad input (message
// on stderr), standard input passed through.
TEST(OmpWait, OutputAndExitStatusAsWithoutReexecution) {
  for (const std::string& args : {std::string("--print-default-scene"), std::string("--threads x"),
                                 std::string("--set material.young=-1"), std::string("--print-columns")}) {
    const CliResult a = run_cli(cd() + kNoWait + kRun, args);
    const CliResult b = run_cli(cd() + kNoWait + "OMP_WAIT_POLICY=passive " + kRun, args);
    EXPECT_EQ(a.exit_status, b.exit_status) << args;
    EXPECT_EQ(a.out, b.out) << args;
    EXPECT_EQ(a.err, b.err) << args;
  }
  // a scene read from standard input (/dev/stdin) after the re-execution
  const CliResult piped = run_cli(cd() + "cat " + scene() + " | " + kNoWait + kRun, "/dev/stdin");
  EXPECT_EQ(piped.exit_status, 0) << piped.err;
  EXPECT_NE(piped.out.find("(munsat-run's default)"), std::string::npos) << piped.out;
}

// The re-executed program is the process its parent started (same pid: the guard is in that pid's
// environment), and a signal to that pid ends it as before (shell status 128 + SIGTERM).
TEST(OmpWait, SamePidAndSignals) {
  for (const std::string& env : {kNoWait, kNoWait + "OMP_WAIT_POLICY=passive "}) {
    const fs::path script = dir() / "signal.sh";
    {
      std::ofstream f(script);
      f << "cd " << dir().string() << "\n"
        << env << kRun << " " << scene() << " --set particles.count=3000 --set stage.1.max_steps=100000000"
        << " --set stage.1.unbalanced_tol=1e-12 --threads 1 --quiet >/dev/null &\n"
        << "pid=$!\nsleep 1\n"
        << "tr '\\0' '\\n' < /proc/$pid/environ | grep -c '^" << munsat::runtime::kGuard << "=1$'\n"
        << "kill -TERM $pid\nwait $pid\necho status $?\n";
    }
    const CliResult r = run_cli("sh " + script.string(), "");
    const bool reexec = env == kNoWait;
    EXPECT_EQ(r.out, std::string(reexec ? "1\n" : "0\n") + "status 143\n") << r.err;
  }
}
