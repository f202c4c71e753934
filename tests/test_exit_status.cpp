// The exit-status table of README.md ("Exit statuses") against common/exit_status.hpp, and each
// status produced by the programs in a case that calls for it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>

#include "common/exit_status.hpp"
#include "tests/cli_runner.hpp"
#include "tests/fault_support.hpp"

namespace fs = std::filesystem;
using munsat::testing::CliResult;

namespace {

const std::string kTablegen = std::string(MUNSAT_BINARY_DIR) + "/tablegen/munsat-tablegen";
const std::string kRun = std::string(MUNSAT_BINARY_DIR) + "/runtime/munsat-run";

fs::path dir() {
  static const fs::path d = fs::temp_directory_path() / ("munsat_test_exit_status_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

// Rows "| N | meaning |" of the README section "## Exit statuses".
std::map<int, std::string> readme_table() {
  std::ifstream in(std::string(MUNSAT_SOURCE_DIR) + "/README.md");
  std::string line;
  bool in_section = false;
  std::map<int, std::string> rows;
  const std::regex row(R"(^\| (\d+) \| (.+) \|$)");
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## Exit statuses";
    std::smatch m;
    if (in_section && std::regex_match(line, m, row)) rows[std::stoi(m[1])] = m[2];
  }
  return rows;
}

}  // namespace

TEST(ExitStatus, ReadmeTableMatchesTheCode) {
  const auto rows = readme_table();
  ASSERT_EQ(rows.size(), 5u);
  const std::map<int, std::string> expected{{munsat::kExitOk, "success"},
                                            {munsat::kExitInternal, "internal error"},
                                            {munsat::kExitBadInput, "bad input"},
                                            {munsat::kExitRunFailed, "the computation failed"},
                                            {munsat::kExitIoFailed, "a write failed"}};
  for (const auto& [status, start] : expected) {
    ASSERT_TRUE(rows.count(status)) << status;
    EXPECT_EQ(rows.at(status).rfind(start, 0), 0u) << status << ": " << rows.at(status);
  }
}

TEST(ExitStatus, TablegenProducesEachStatus) {
  EXPECT_EQ(munsat::testing::run_cli(kTablegen, "--version").exit_status, munsat::kExitOk);
  EXPECT_EQ(munsat::testing::run_cli(kTablegen, "rupture --r 1 --theta 0 --ustar 0").exit_status, munsat::kExitOk);
  EXPECT_EQ(munsat::testing::run_cli(kTablegen, "rupture --r x --theta 0 --ustar 0").exit_status, munsat::kExitBadInput);
  EXPECT_EQ(munsat::testing::run_cli(kTablegen, "rupture --r 0.5 --theta 0 --ustar 0").exit_status, munsat::kExitBadInput);
  const std::string spec = (dir() / "spec.toml").string();
  std::ofstream(spec) << "[material]\nname = \"w\"\nsurface_tension = 0.073\ntheta_deg = [0.0, 30.0]\n"
                         "[grid]\nustar = [5.0, 20.0]\nr = [1.0, 2.0]\nn_gap = 5\n";
  munsat::testing::TinyDisk disk(dir() / "tiny", 8192);
  const CliResult full = munsat::testing::run_cli(
      disk.prefix() + kTablegen, "generate --spec " + spec + " --out " + (disk.dir() / "t.h5").string() + " --quiet");
  EXPECT_EQ(full.exit_status, munsat::kExitIoFailed) << full.err;
}

TEST(ExitStatus, RunProducesEachStatus) {
  const std::string cd = "cd " + dir().string() + " && ";
  EXPECT_EQ(munsat::testing::run_cli(cd + kRun, "--help").exit_status, munsat::kExitOk);
  EXPECT_EQ(munsat::testing::run_cli(cd + kRun, "--set particles.count=30 --stop-after 5 --quiet").exit_status,
            munsat::kExitOk);
  EXPECT_EQ(munsat::testing::run_cli(cd + kRun, "--threads x").exit_status, munsat::kExitBadInput);
  EXPECT_EQ(munsat::testing::run_cli(cd + kRun, "--set material.young=-1").exit_status, munsat::kExitBadInput);
}
