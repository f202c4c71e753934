// `munsat-tablegen solve|rupture` run as a program: JSON output (keys, full precision, agreement with
// the independent reference) and bad inputs (exit status 2, one message naming the key).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/cli_runner.hpp"
#include "tests/reference_meridian.hpp"

namespace {

constexpr double deg = std::numbers::pi / 180.0;

using RunResult = munsat::testing::CliResult;

RunResult run(const std::string& arguments) {
  return munsat::testing::run_cli(MUNSAT_BINARY_DIR "/tablegen/munsat-tablegen", arguments);
}

const char* const kKeys[] = {"r", "theta_deg", "ustar", "gap", "delta1_deg", "delta2_deg", "volume", "force",
                             "energy", "area", "neck_radius", "rupture_gap", "mu_Vw", "mu_Ssw", "mu_Saw",
                             "mu_Gamma", "identity_residual"};

void expect_complete_bridge(const nlohmann::json& j) {
  for (const char* key : kKeys) {
    ASSERT_TRUE(j.contains(key)) << key;
    if (j[key].is_array()) {
      ASSERT_EQ(j[key].size(), 2u) << key;
      EXPECT_TRUE(std::isfinite(j[key][0].get<double>()) && std::isfinite(j[key][1].get<double>())) << key;
    } else {
      EXPECT_TRUE(std::isfinite(j[key].get<double>())) << key;
    }
  }
}

TEST(BridgeCli, SolveAtDelta1MatchesReference) {
  const RunResult r = run("solve --r 3 --theta 20 --ustar 15 --delta1 25");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // exactly one JSON object
  expect_complete_bridge(j);
  const auto q = munsat::reference::ReferenceFamily(3.0, 20.0, 15.0).at_delta1(25.0 * deg);
  EXPECT_NEAR(j["volume"].get<double>(), q.volume, 1e-8 * q.volume);
  EXPECT_NEAR(j["force"].get<double>(), q.force, 1e-8 * q.force);
  EXPECT_NEAR(j["gap"].get<double>(), q.gap, 1e-8 * std::fabs(q.gap));
  EXPECT_NEAR(j["mu_Saw"][1].get<double>(), q.mu_Saw[1], 1e-8 * q.mu_Saw[1]);
  EXPECT_GT(j["rupture_gap"].get<double>(), j["gap"].get<double>());
  EXPECT_LT(j["identity_residual"].get<double>(), 1e-8);
}

TEST(BridgeCli, SolveAtGapIsOnTheStableBranch) {
  const RunResult r = run("solve --r 2 --theta 30 --ustar 10 --gap 0.05");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  expect_complete_bridge(j);
  EXPECT_NEAR(j["gap"].get<double>(), 0.05, 1e-12);
  const RunResult fold = run("rupture --r 2 --theta 30 --ustar 10");
  ASSERT_EQ(fold.exit_status, 0) << fold.err;
  const auto f = nlohmann::json::parse(fold.out);
  expect_complete_bridge(f);
  EXPECT_EQ(f["gap"].get<double>(), f["rupture_gap"].get<double>());
  EXPECT_EQ(j["rupture_gap"].get<double>(), f["rupture_gap"].get<double>());
  EXPECT_GT(j["volume"].get<double>(), f["volume"].get<double>());  // stable = larger volume
  EXPECT_GT(j["delta1_deg"].get<double>(), f["delta1_deg"].get<double>());
}

TEST(BridgeCli, PrintsFullPrecision) {
  // nlohmann::json prints the shortest decimal that round-trips the double: a generic value then
  // carries 15-17 significant digits (a 6-digit printf would lose the solver's accuracy).
  const RunResult r = run("solve --r 1 --theta 0 --ustar 0 --delta1 20");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const std::string volume_text = r.out.substr(r.out.find("\"volume\":") + 9);
  const std::string digits = volume_text.substr(0, volume_text.find_first_of(",\n"));
  int significant = 0;
  bool leading = true;
  for (char c : digits) {
    if (c >= '1' && c <= '9') leading = false;
    if (!leading && c >= '0' && c <= '9') ++significant;
  }
  EXPECT_GE(significant, 15) << digits;
}

TEST(BridgeCli, ZeroSuctionSolveWorks) {
  const RunResult r = run("solve --r 5 --theta 0 --ustar 0 --gap 0.1");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  expect_complete_bridge(nlohmann::json::parse(r.out));
}

struct BadInput {
  const char* arguments;
  const char* key;
  const char* value;
};

TEST(BridgeCli, BadInputsExitWithStatusTwoAndNameTheKey) {
  const BadInput cases[] = {
      {"solve --r 0.5 --theta 0 --ustar 1 --gap 0.1", "r", "0.5"},
      {"solve --r 1 --theta 90 --ustar 1 --gap 0.1", "theta", "90"},
      {"solve --r 1 --theta -5 --ustar 1 --gap 0.1", "theta", "-5"},
      {"solve --r 1 --theta 0 --ustar -1 --gap 0.1", "ustar", "-1"},
      {"solve --r 1 --theta 0 --ustar 1 --gap -0.1", "gap", "-0.1"},
      {"solve --r 1 --theta 0 --ustar 1 --gap 2", "gap", "2"},
      {"solve --r 1 --theta 0 --ustar 1 --delta1 95", "delta1", "95"},
      {"solve --r 1 --theta 0 --ustar 1 --delta1 -3", "delta1", "-3"},
      {"solve --r 1 --theta 0 --ustar 1 --gap 0.1 --delta1 10", "gap/delta1", "both"},
      {"solve --r 1 --theta 0 --ustar 1", "gap/delta1", "neither"},
      {"solve --r 1 --theta 0 --ustar 1 --gap 0.1 --rel-tol 0", "rel-tol", "0"},
      {"rupture --r 0.9 --theta 0 --ustar 1", "r", "0.9"},
      {"rupture --r 1 --theta 0 --ustar nan", "ustar", "nan"},
  };
  for (const auto& c : cases) {
    const RunResult r = run(c.arguments);
    EXPECT_EQ(r.exit_status, 2) << c.arguments << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << c.arguments << ": printed " << r.out;
    EXPECT_NE(r.err.find(std::string("invalid ") + c.key + " = " + c.value), std::string::npos)
        << c.arguments << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one message line: " << r.err;
  }
}

}  // namespace
