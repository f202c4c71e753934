// Hertz-Mindlin with rolling resistance selected by scene keys, in a dry-then-wet packing run:
// bitwise the same at 1 and 3 threads, after a checkpoint (written at 2 threads) and resume at 3, and for each SIMD
// variant; bad values of the new keys are refused naming the key and the range.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/input_error.hpp"
#include "runtime/runner.hpp"
#include "tests/cli_runner.hpp"
#include "tests/test_files.hpp"
#include "tests/wet_test_support.hpp"

namespace fs = std::filesystem;
using namespace munsat::runtime;

namespace {

std::string scene(const std::string& dir) {
  return R"([material]
normal = "hertz"
tangential = "mindlin"
rolling = "epsd"
poisson = 0.25
rolling_friction = 0.1
young = 1.0e9
friction_deg = 30.0
table = ")" + wet_test::table_path() + R"("
[particles]
count = 1200
[output]
dir = ")" + dir + R"("
every = 50
csv = "series.csv"
checkpoint = "ck.bin"
progress_interval = 0
[[stage]]
type = "generate"
porosity = 0.66
seed = 3
[[stage]]
type = "compact"
p = 20.0e3
friction_deg = 0.0
max_rate = 2500.0
max_steps = 500
[[stage]]
type = "wet"
u_c = 116800.0
p = 20.0e3
max_steps = 100
[[stage]]
type = "strain_path"
R = 1.0
rate = 50.0
target = 1.0
max_steps = 150
)";
}

std::string tmpdir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("munsat_laws_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

RunOptions with_threads(int threads, std::int64_t stop_after = -1) {
  RunOptions o;
  o.quiet = true;
  o.threads = threads;
  o.stop_after = stop_after;
  return o;
}

void expect_same_state(const Engine& a, const Engine& b, const std::string& what) {
  EXPECT_EQ(a.step, b.step) << what;
  for (int d = 0; d < 3; ++d) {
    EXPECT_TRUE(a.particles().s[d] == b.particles().s[d]) << what << ": positions";
    EXPECT_TRUE(a.particles().w[d] == b.particles().w[d]) << what << ": spins";
    EXPECT_TRUE(a.pairs.fs[d] == b.pairs.fs[d]) << what << ": tangential history";
    EXPECT_TRUE(a.pairs.rolling[d] == b.pairs.rolling[d]) << what << ": rolling history";
  }
  EXPECT_TRUE(a.pairs.bridge == b.pairs.bridge) << what << ": bridges";
  EXPECT_TRUE(a.sums.sigma == b.sums.sigma) << what << ": stress";
}

}  // namespace

TEST(ContactLawRuns, HertzMindlinRollingIsBitwiseTheSameAtAnyThreadCountAndAfterResume) {
  const std::string d1 = tmpdir("t1"), d3 = tmpdir("t3"), dr = tmpdir("resume");
  Runner a(parse_scene(scene(d1), "a", {}), with_threads(1));
  a.run();
  ASSERT_TRUE(a.eng.rolling());
  // the laws did act: rolling moments and Mindlin histories on many contacts, bridges formed
  std::size_t rolling = 0, bridges = 0;
  for (std::size_t k = 0; k < a.eng.pairs.size(); ++k) {
    rolling += a.eng.pairs.rolling[0][k] != 0.0;
    bridges += a.eng.pairs.bridge[k];
  }
  EXPECT_GT(rolling, 300u);
  EXPECT_GT(bridges, 300u);
  Runner c(parse_scene(scene(d3), "c", {}), with_threads(3));
  c.run();
  expect_same_state(a.eng, c.eng, "3 threads");
  EXPECT_TRUE(munsat::testing::slurp(fs::path(d1) / "series.csv") == munsat::testing::slurp(fs::path(d3) / "series.csv"));
  // stopped in the wet strain path, resumed at another thread count
  Runner s(parse_scene(scene(dr), "s", {}), with_threads(2, a.eng.step - 100));
  ASSERT_EQ(s.run(), 1);
  auto r = Runner::from_checkpoint((fs::path(dr) / "ck.bin").string(), {}, with_threads(3));
  r->run();
  expect_same_state(a.eng, r->eng, "resumed");
  EXPECT_TRUE(munsat::testing::slurp(fs::path(d1) / "series.csv") == munsat::testing::slurp(fs::path(dr) / "series.csv"));
  for (const auto& d : {d1, d3, dr}) fs::remove_all(d);
}

TEST(ContactLawRuns, SimdVariantsGiveBitwiseTheSameRun) {
  const std::string binary = std::string(MUNSAT_BINARY_DIR) + "/runtime/munsat-run";
  std::vector<std::string> series, checkpoints;
  std::vector<std::string> dirs;
  for (const std::string variant : {"sse2", "sse4.2", "avx2"}) {
    const std::string dir = tmpdir("simd" + variant);
    dirs.push_back(dir);
    {
      std::ofstream(fs::path(dir) / "scene.toml") << scene(".");  // (the checkpoint holds the scene text)
    }
    const auto run = munsat::testing::run_cli("cd " + dir + " && MUNSAT_SIMD=" + variant + " " + binary,
                                              "scene.toml --threads 2 --set stage.1.max_steps=300 --set stage.3.max_steps=60");
    ASSERT_EQ(run.exit_status, 0) << variant << ": " << run.err;
    series.push_back(munsat::testing::slurp(fs::path(dir) / "series.csv"));
    checkpoints.push_back(munsat::testing::slurp(fs::path(dir) / "ck.bin"));
  }
  for (std::size_t k = 1; k < series.size(); ++k) {
    EXPECT_TRUE(series[k] == series[0]) << "time series, variant " << k;
    EXPECT_TRUE(checkpoints[k] == checkpoints[0]) << "checkpoint, variant " << k;
  }
  for (const auto& d : dirs) fs::remove_all(d);
}

TEST(ContactLawRuns, BadLawKeysAreRefusedNamingKeyValueAndRange) {
  auto error_of = [](const std::string& text) -> std::string {
    try {
      parse_scene(text + "[[stage]]\ntype = \"generate\"\n", "bad", {});
    } catch (const munsat::InputError& e) {
      return e.what();
    }
    return "";
  };
  const std::string normal = error_of("[material]\nnormal = \"hooke\"\n");
  EXPECT_NE(normal.find("material.normal"), std::string::npos) << normal;
  EXPECT_NE(normal.find("\"linear\", \"hertz\""), std::string::npos) << normal;
  const std::string nu = error_of("[material]\nnormal = \"hertz\"\npoisson = 0.7\n");
  EXPECT_NE(nu.find("material.poisson"), std::string::npos) << nu;
  EXPECT_NE(nu.find("0.7"), std::string::npos) << nu;
  EXPECT_NE(nu.find("(-1, 0.5)"), std::string::npos) << nu;
  const std::string mu = error_of("[material]\nrolling = \"epsd\"\nrolling_friction = -0.1\n");
  EXPECT_NE(mu.find("material.rolling_friction"), std::string::npos) << mu;
  EXPECT_NE(mu.find("[0, 1]"), std::string::npos) << mu;
  // a key of a law that is not selected
  const std::string unused = error_of("[material]\nrolling_friction = 0.1\n");
  EXPECT_NE(unused.find("material.rolling_friction"), std::string::npos) << unused;
  EXPECT_NE(unused.find("unknown key"), std::string::npos) << unused;
}
