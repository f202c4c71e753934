// The SIMD variants of the contact-law block and the integrator (runtime/force_pass_kernel.hpp, runtime/integrator.cpp: baseline
// SSE2, SSE4.2, AVX2, chosen at run time; MUNSAT_SIMD caps the choice) must give bitwise the same
// run: the same scene through munsat-run with each variant, dry stages then wet ones, compared
// byte for byte (time series and checkpoint).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_runner.hpp"
#include "tests/test_files.hpp"
#include "tests/wet_test_support.hpp"

namespace fs = std::filesystem;

namespace {

using munsat::testing::slurp;

std::string scene() {
  return R"([material]
friction_deg = 30.0
surface_tension = 0.073
contact_angle = 0.0
table = ")" + wet_test::table_path() + R"("
[particles]
count = 1500
[output]
every = 50
csv = "series.csv"
checkpoint = "ck.bin"
progress_interval = 0
[[stage]]
type = "generate"
porosity = 0.68
seed = 5
[[stage]]
type = "compact"
p = 20.0e3
friction_deg = 0.0
max_rate = 2500.0
max_steps = 2500
[[stage]]
type = "wet"
u_c = 116800.0
p = 20.0e3
max_steps = 300
[[stage]]
type = "strain_path"
R = 1.0
rate = 50.0
target = 1.0
max_steps = 400
)";
}

}  // namespace

TEST(SimdVariants, BaselineSse42AndAvx2GiveBitwiseTheSameRun) {
  const fs::path root = fs::temp_directory_path() / ("munsat_simd_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  {
    std::ofstream(root / "scene.toml") << scene();
  }
  const std::string binary = std::string(MUNSAT_BINARY_DIR) + "/runtime/munsat-run";
  std::vector<std::string> names, series, checkpoints;
  for (const std::string variant : {"sse2", "sse4.2", "avx2"}) {
    const fs::path dir = root / variant;
    fs::create_directories(dir);
    const auto r = munsat::testing::run_cli("cd " + dir.string() + " && MUNSAT_SIMD=" + variant + " " + binary,
                                            "../scene.toml --threads 2");
    ASSERT_EQ(r.exit_status, 0) << variant << ": " << r.err;
    // the summary names the kernels that ran (capped by MUNSAT_SIMD, never above the CPU's)
    const auto at = r.out.find(" kernels)");
    ASSERT_NE(at, std::string::npos) << r.out;
    const auto from = r.out.rfind(", ", at);
    names.push_back(r.out.substr(from + 2, at - from - 2));
    series.push_back(slurp(dir / "series.csv"));
    checkpoints.push_back(slurp(dir / "ck.bin"));
    EXPECT_GT(series.back().size(), 1000u) << variant;
    // the wet stages ran with bridges at many contacts (the wet kernel is exercised)
    const auto wet = r.out.find("  wet: u_c = ");
    ASSERT_NE(wet, std::string::npos) << r.out;
    EXPECT_GT(std::stoi(r.out.substr(r.out.find(" Pa, ", wet) + 5)), 1000) << r.out.substr(wet, 120);
  }
  EXPECT_NE(names[0], "AVX2");
  EXPECT_NE(names[0], "SSE4.2");  // sse2 asked: the baseline
  for (std::size_t k = 1; k < names.size(); ++k) {
    // (compared as booleans: a failure would otherwise print both files)
    EXPECT_TRUE(series[k] == series[0]) << "time series: " << names[k] << " vs " << names[0];
    EXPECT_TRUE(checkpoints[k] == checkpoints[0]) << "checkpoint: " << names[k] << " vs " << names[0];
  }
  if (names[2] != "AVX2") std::printf("note: this CPU ran only %s and %s\n", names[0].c_str(), names[1].c_str());
  fs::remove_all(root);
  // a bad value is refused with a message naming it, before any output is written
  const fs::path bad = root / "bad";
  fs::create_directories(bad);
  {
    std::ofstream(bad / "scene.toml") << scene();
  }
  const auto r = munsat::testing::run_cli("cd " + bad.string() + " && MUNSAT_SIMD=avx512 " + binary, "scene.toml");
  EXPECT_NE(r.exit_status, 0);
  EXPECT_NE(r.err.find("MUNSAT_SIMD = 'avx512'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(bad / "series.csv"));
  fs::remove_all(root);
}
