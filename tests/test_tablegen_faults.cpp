// munsat-tablegen under hostile input and faults: exit statuses (CLI parse errors, bad tables),
// parameter ranges checked against analytic limits, gaps within round-off of contact, contact
// angles near 90 deg against independent solutions, the memory guard, and generate under kill -9,
// a full disk and byte corruption of the table it wrote.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "common/table_reader.hpp"
#include "tests/cli_runner.hpp"
#include "tests/fault_support.hpp"
#include "tests/tablegen_cli_support.hpp"

namespace fs = std::filesystem;
using munsat::testing::CliResult;

namespace {

const std::string& kExe = munsat::testing::kTablegenExe;

CliResult run(const std::string& args) { return munsat::testing::run_cli(kExe, args); }

fs::path dir() { return munsat::testing::scratch_dir("tablegen_faults"); }

const std::string kSpec = munsat::testing::small_table_spec("fault water");

std::string spec_file(const std::string& name, const std::string& text) {
  return munsat::testing::write_spec(dir(), name, text);
}

// A small table, generated once per test program.
const std::string& small_table() {
  static const std::string t = [] {
    const std::string out = (dir() / "small.h5").string();
    const CliResult g = run("generate --spec " + spec_file("small.toml", kSpec) + " --out " + out + " --quiet");
    EXPECT_EQ(g.exit_status, 0) << g.err;
    return out;
  }();
  return t;
}

nlohmann::json solve_json(const std::string& args) {
  const CliResult r = run(args);
  EXPECT_EQ(r.exit_status, 0) << args << "\n" << r.err;
  return r.exit_status == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
}

}  // namespace

TEST(TablegenFaults, CliParseErrorsExitTwoWithTheParsersMessage) {
  const char* cases[] = {
      "solve --r abc --theta 0 --ustar 1 --gap 0",  // not a number
      "solve --theta 0 --ustar 1 --gap 0",          // required option missing
      "solve --r 1 --theta 0 --ustar 1 --gap 0 --bogus",
      "no-such-command",
      "",                                           // no subcommand
      "query --table",                              // option without its value
  };
  for (const char* c : cases) {
    const CliResult r = run(c);
    EXPECT_EQ(r.exit_status, 2) << c << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << c;
  }
  EXPECT_EQ(run("--help").exit_status, 0);
  EXPECT_EQ(run("solve --help").exit_status, 0);
}

TEST(TablegenFaults, BadTableInQueryExitsTwo) {
  const std::string text = (dir() / "not_a_table.h5").string();
  std::ofstream(text) << "not a table\n";
  const CliResult r = run("query --table " + text + " --r 1 --theta 0 --ustar 10 --gap 0");
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_NE(r.err.find("not_a_table.h5"), std::string::npos) << r.err;
  const CliResult missing = run("query --table " + (dir() / "missing.h5").string() + " --r 1 --theta 0 --ustar 10 --gap 0");
  EXPECT_EQ(missing.exit_status, 2) << missing.err;
}

TEST(TablegenFaults, HugeRadiusRatioOrSuctionIsARangeError) {
  for (const char* c : {"solve --r 1e300 --theta 0 --ustar 10 --gap 0", "rupture --r 1e13 --theta 0 --ustar 1"}) {
    const CliResult r = run(c);
    EXPECT_EQ(r.exit_status, 2) << c << "\n" << r.err;
    EXPECT_NE(r.err.find("invalid r = "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("r <= 1e+12"), std::string::npos) << r.err;
  }
  for (const char* c : {"solve --r 1 --theta 0 --ustar 1e300 --gap 0", "rupture --r 1 --theta 0 --ustar 1e13"}) {
    const CliResult r = run(c);
    EXPECT_EQ(r.exit_status, 2) << c << "\n" << r.err;
    EXPECT_NE(r.err.find("invalid ustar = "), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("CVODES"), std::string::npos) << r.err;
  }
}

// At the ends of the allowed ranges the solver still follows the analytic limits.
TEST(TablegenFaults, RangeEndsFollowTheAnalyticLimits) {
  // Sphere-plane limit (r -> infinity at fixed u*/r): F* r and d_rupt r tend to constants.
  const auto a = solve_json("rupture --r 1e9 --theta 0 --ustar 1e9");
  const auto b = solve_json("rupture --r 1e12 --theta 0 --ustar 1e12");
  ASSERT_FALSE(a.is_null() || b.is_null());
  EXPECT_NEAR(b["force"].get<double>() * 1e12, a["force"].get<double>() * 1e9, 1e-6 * a["force"].get<double>() * 1e9);
  EXPECT_NEAR(b["gap"].get<double>() * 1e12, a["gap"].get<double>() * 1e9, 1e-6 * a["gap"].get<double>() * 1e9);
  // Large suction at contact, r = 1, theta = 0: F* -> 1 with 1 - F* ~ u*^(-1/2) (a thin toroidal bridge).
  const auto c = solve_json("solve --r 1 --theta 0 --ustar 1e10 --gap 0");
  const auto d = solve_json("solve --r 1 --theta 0 --ustar 1e12 --gap 0");
  ASSERT_FALSE(c.is_null() || d.is_null());
  const double kc = (1.0 - c["force"].get<double>()) * 1e5, kd = (1.0 - d["force"].get<double>()) * 1e6;
  EXPECT_NEAR(kd, kc, 1e-3 * kc);
}

TEST(TablegenFaults, GapWithinRoundOffOfZeroIsContact) {
  const auto j = solve_json("solve --r 1 --theta 0 --ustar 10 --gap -1.1e-17");
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j["gap"].get<double>(), 0.0);
  const auto z = solve_json("solve --r 1 --theta 0 --ustar 10 --gap 0");
  ASSERT_FALSE(z.is_null());
  EXPECT_EQ(z["gap"].get<double>(), 0.0);
  EXPECT_EQ(z["force"].get<double>(), j["force"].get<double>());
  const CliResult overlap = run("solve --r 1 --theta 0 --ustar 10 --gap -1e-10");
  EXPECT_EQ(overlap.exit_status, 2);
  EXPECT_NE(overlap.err.find("invalid gap = -1e-10"), std::string::npos) << overlap.err;
}

// Independent solutions of the Laplace-Young problem near theta = 90 deg (a shooting solution of the
// same equations in arc length, outside this code): r = 1, u* = 10.
TEST(TablegenFaults, ContactAngleNearNinetyDegrees) {
  const auto c = solve_json("solve --r 1 --theta 89.95 --ustar 10 --gap 0");
  ASSERT_FALSE(c.is_null());
  EXPECT_NEAR(c["force"].get<double>(), 5.823e-4, 0.5e-3 * 5.823e-4 + 0.5e-7);
  EXPECT_NEAR(c["delta1_deg"].get<double>(), 0.03327, 0.5e-5);
  const auto f = solve_json("rupture --r 1 --theta 89.97 --ustar 10");
  ASSERT_FALSE(f.is_null());
  EXPECT_NEAR(f["gap"].get<double>(), 9.12e-8, 0.5e-10);
  // Closer to 90 deg: a value or a refusal with the reason, never a wrong value with exit 0. The
  // fold gap scales as (90 deg - theta)^2 near 90 deg (checked here against 89.97 deg).
  const double ref = f["gap"].get<double>() / (0.03 * 0.03);
  for (const char* theta : {"89.99", "89.999", "89.9999", "89.99999", "89.999999"}) {
    const CliResult r = run(std::string("rupture --r 1 --theta ") + theta + " --ustar 10");
    ASSERT_EQ(r.exit_status, 0) << theta << ": " << r.err;
    const double eps = 90.0 - std::stod(theta);
    const double gap = nlohmann::json::parse(r.out)["gap"].get<double>();
    EXPECT_NEAR(gap / (eps * eps), ref, 0.01 * ref) << "theta " << theta;
  }
  for (const char* theta : {"89.9999995", "89.99999999999999"}) {
    const CliResult r = run(std::string("rupture --r 1 --theta ") + theta + " --ustar 10");
    EXPECT_EQ(r.exit_status, 2) << theta << ": " << r.err;
    EXPECT_NE(r.err.find("invalid theta"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("round-off"), std::string::npos) << r.err;
  }
}

TEST(TablegenFaults, GridTooLargeForTheMachineIsRefusedBeforeAllocating) {
  const std::string huge = spec_file("huge.toml", R"(
[material]
name = "huge"
surface_tension = 0.073
theta_deg = [0.0, 30.0]
[grid]
ustar = { min = 1.0, max = 5000.0, count = 100000 }
r = { min = 1.0, max = 10.0, count = 100000 }
n_gap = 9
)");
  const CliResult r = run("generate --spec " + huge + " --out " + (dir() / "huge.h5").string() + " --quiet");
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_NE(r.err.find("invalid grid = u* 100000 x theta 2 x r 100000 x gap 9"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("needs about"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir() / "huge.h5"));
  // The guard against a given limit: the small table needs ~100 kB.
  const std::string small = spec_file("guarded.toml", kSpec);
  const CliResult g = run("generate --spec " + small + " --out " + (dir() / "g.h5").string() + " --quiet");
  EXPECT_EQ(g.exit_status, 0) << g.err;
  const CliResult limited = munsat::testing::run_cli(
      "MUNSAT_MEMORY_LIMIT_BYTES=10000 " + kExe, "generate --spec " + small + " --out " + (dir() / "l.h5").string() + " --quiet");
  EXPECT_EQ(limited.exit_status, 2) << limited.err;
  EXPECT_NE(limited.err.find("1e-05 GB are available"), std::string::npos) << limited.err;
}

TEST(TablegenFaults, KilledGenerateLeavesNoFileUnderTheFinalName) {
  const std::string spec = spec_file("kill.toml", kSpec);
  std::mt19937 rng(12);
  std::uniform_int_distribution<int> delay_us(0, 400000);
  int killed = 0;
  for (int round = 0; round < 6; ++round) {
    const std::string out = (dir() / ("killed_" + std::to_string(round) + ".h5")).string();
    int status = -1;
    const bool was_killed = munsat::testing::kill_after({kExe, "generate", "--spec", spec, "--out", out, "--quiet"},
                                                        std::chrono::microseconds(delay_us(rng)),
                                                        (dir() / "kill.log").string(), &status);
    if (was_killed) {
      ++killed;
      // Under the final name there is nothing, or (a kill that landed after the atomic rename, the
      // table already complete) a whole, valid table: never a partial one.
      if (fs::exists(out)) {
        EXPECT_NO_THROW(munsat::TableFile t(out)) << "round " << round;
      }
    } else {
      EXPECT_EQ(status, 0);
      EXPECT_NO_THROW(munsat::TableFile t(out));  // completed: a whole, valid table
    }
  }
  EXPECT_GE(killed, 3);
}

TEST(TablegenFaults, FullDiskFailsNamingTheFile) {
  munsat::testing::TinyDisk disk(dir() / "tiny", 16384);  // the small table is ~130 kB
  const std::string out = (disk.dir() / "t.h5").string();
  const CliResult r = munsat::testing::run_cli(
      disk.prefix() + kExe, "generate --spec " + spec_file("disk.toml", kSpec) + " --out " + out + " --quiet");
  EXPECT_EQ(r.exit_status, 4) << r.err;
  EXPECT_NE(r.err.find(out), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("write failed"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".tmp"));
}

// A sample of the 1,000-case run of bench/faults: every single-byte change of a table is refused.
TEST(TablegenFaults, CorruptedTableBytesAreRefused) {
  const std::vector<char> good = munsat::testing::read_bytes(small_table());
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pos(0, good.size() - 1);
  std::uniform_int_distribution<int> flip(1, 255);
  const std::string bad = (dir() / "corrupt.h5").string();
  for (int k = 0; k < 40; ++k) {
    std::vector<char> b = good;
    const std::size_t at = pos(rng);
    b[at] = char(b[at] ^ flip(rng));
    munsat::testing::write_bytes(bad, b);
    const CliResult r = run("query --table " + bad + " --r 1.2 --theta 10 --ustar 30 --gap 0.01");
    EXPECT_EQ(r.exit_status, 2) << "byte " << at << ": " << r.err;
    EXPECT_NE(r.err.find("corrupt.h5"), std::string::npos) << r.err;
  }
}

TEST(TablegenFaults, ContentDigestIdentifiesTheTable) {
  const std::string again = (dir() / "again.h5").string();
  ASSERT_EQ(run("generate --spec " + spec_file("again.toml", kSpec) + " --out " + again + " --quiet").exit_status, 0);
  const std::string d1 = munsat::TableFile(small_table()).header().meta.content_digest;
  const std::string d2 = munsat::TableFile(again).header().meta.content_digest;
  EXPECT_EQ(d1.rfind("crc32:", 0), 0u) << d1;
  EXPECT_EQ(d1, d2);  // same spec, same content
  std::string other_spec = kSpec;
  other_spec.replace(other_spec.find("n_gap = 9"), 9, "n_gap = 7");
  const std::string other = (dir() / "other.h5").string();
  ASSERT_EQ(run("generate --spec " + spec_file("other.toml", other_spec) + " --out " + other + " --quiet").exit_status, 0);
  EXPECT_NE(munsat::TableFile(other).header().meta.content_digest, d1);
}
