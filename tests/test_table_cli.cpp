// munsat-tablegen generate / query as a user runs them: exit codes, messages, output files, JSON.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/cli_runner.hpp"
#include "tests/tablegen_cli_support.hpp"

namespace fs = std::filesystem;

namespace {

const std::string& kExe = munsat::testing::kTablegenExe;

fs::path dir() { return munsat::testing::scratch_dir("table_cli"); }

struct CliRun {
  int status;
  std::string out;  // stdout + stderr
};

CliRun run(const std::string& args) {
  const munsat::testing::CliResult r = munsat::testing::run_cli(kExe, args);
  return {r.exit_status, r.out + r.err};
}

std::string spec_file(const std::string& name, const std::string& text) {
  return munsat::testing::write_spec(dir(), name, text);
}

const std::string kSpec = munsat::testing::small_table_spec("cli water");

}  // namespace

TEST(TableCli, GenerateThenQuery) {
  const std::string out = (dir() / "t.h5").string();
  const CliRun g = run("generate --spec " + spec_file("good.toml", kSpec) + " --out " + out + " --threads 2 --quiet");
  ASSERT_EQ(g.status, 0) << g.out;
  EXPECT_NE(g.out.find("bridges 576"), std::string::npos) << g.out;
  EXPECT_NE(g.out.find("worst identity residual"), std::string::npos);
  EXPECT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".tmp"));

  const CliRun q = run("query --table " + out + " --r 1.3 --theta 27 --ustar 33 --gap 0.01");
  ASSERT_EQ(q.status, 0) << q.out;
  const auto j = nlohmann::json::parse(q.out);
  for (const char* k : {"lookup", "direct", "rel_error"}) ASSERT_TRUE(j.contains(k)) << q.out;
  for (const char* k : {"r", "theta_deg", "ustar", "gap", "delta1_deg", "delta2_deg", "volume", "force", "energy",
                        "area", "neck_radius", "rupture_gap", "mu_Vw", "mu_Ssw", "mu_Saw", "mu_Gamma"}) {
    EXPECT_TRUE(j["lookup"].contains(k)) << k;
    EXPECT_TRUE(j["direct"].contains(k)) << k;
  }
  // A coarse test grid: the lookup is close to, not equal to, the direct solve.
  EXPECT_LT(j["rel_error"]["force"].get<double>(), 1e-2);
  EXPECT_GT(j["rel_error"]["force"].get<double>(), 0.0);
  EXPECT_NEAR(j["direct"]["gap"].get<double>(), 0.01, 1e-12);
  // generate certifies the table; query reports the certificate of the slice it reads, and the
  // lookup's actual error there is within it (2x: the certificate is measured at check points).
  EXPECT_NE(g.out.find("certificate ("), std::string::npos) << g.out;
  ASSERT_TRUE(j["certified_error"].is_object()) << q.out;
  EXPECT_LE(j["rel_error"]["force"].get<double>(), 2.0 * j["certified_error"]["force"].get<double>());
  EXPECT_TRUE(j["rupture_gap_within_certified"].get<bool>());

  const CliRun lin = run("query --table " + out + " --r 1.3 --theta 27 --ustar 33 --gap 0.01 --method linear");
  ASSERT_EQ(lin.status, 0) << lin.out;
  EXPECT_EQ(nlohmann::json::parse(lin.out)["method"], "linear");
  const CliRun rupt = run("query --table " + out + " --r 1.3 --theta 27 --ustar 33 --gap 5");
  ASSERT_EQ(rupt.status, 0) << rupt.out;
  EXPECT_TRUE(nlohmann::json::parse(rupt.out)["ruptured"].get<bool>());
  const CliRun badtol = run("generate --spec " + spec_file("good2.toml", kSpec) + " --out " + out + " --tolerance 5");
  EXPECT_EQ(badtol.status, 2) << badtol.out;
  EXPECT_NE(badtol.out.find("--tolerance"), std::string::npos) << badtol.out;
  // --tolerance-on: names from the certificate's list, and only with a tolerance.
  const CliRun badq = run("generate --spec " + spec_file("good3.toml", kSpec) + " --out " + out +
                          " --tolerance 1e-3 --tolerance-on force,weight");
  EXPECT_EQ(badq.status, 2) << badq.out;
  EXPECT_NE(badq.out.find("--tolerance-on = force,weight"), std::string::npos) << badq.out;
  EXPECT_NE(badq.out.find("mu_Gamma_tr"), std::string::npos) << badq.out;  // the allowed names
  const CliRun noq = run("generate --spec " + spec_file("good4.toml", kSpec) + " --out " + out + " --tolerance-on all");
  EXPECT_EQ(noq.status, 2) << noq.out;
  EXPECT_NE(noq.out.find("--tolerance-on"), std::string::npos) << noq.out;
}

TEST(TableCli, BadInputsExitWithStatus2NamingTheKey) {
  const std::string bad = kSpec.substr(0, kSpec.find("\nr = [") + 1) + "r = [0.5, 1.5]\nn_gap = 9\n";
  CliRun r = run("generate --spec " + spec_file("bad_r.toml", bad) + " --out " + (dir() / "x.h5").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("grid.r[0] = 0.5"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir() / "x.h5"));

  std::string typo = kSpec;
  typo.replace(typo.find("n_gap"), 5, "n_gaps");
  r = run("generate --spec " + spec_file("typo.toml", typo) + " --out " + (dir() / "x.h5").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("grid.n_gaps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unknown key"), std::string::npos) << r.out;

  r = run("generate --spec " + spec_file("good2.toml", kSpec) + " --out /nonexistent-dir/x.h5");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--out"), std::string::npos) << r.out;

  r = run("generate --spec /nonexistent.toml --out " + (dir() / "x.h5").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--spec"), std::string::npos) << r.out;

  const std::string foreign = spec_file("foreign.h5", "not a table");
  r = run("query --table " + foreign + " --r 1 --theta 0 --ustar 10 --gap 0.01");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("no munsat table header"), std::string::npos) << r.out;

  r = run("query --table " + (dir() / "t.h5").string() + " --r 1 --theta 0 --ustar 10 --gap 0.01 --method spline");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("method"), std::string::npos) << r.out;
}
