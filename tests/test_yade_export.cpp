// `munsat-tablegen export-yade` (tablegen/yade_export.hpp): files read back the way YADE's
// Law2_ScGeom_CapillaryPhys_Capillarity reads them (a separate minimal reader below, not the
// exporter's parse_yade_file), their structure (blocks, rows, grids), every row against a fresh
// BridgeFamily solve at a tighter tolerance, some rows against the independent reference meridian,
// thread independence, and bad options (exit 2 naming the key).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_files.hpp"
#include "common/input_error.hpp"
#include "tablegen/bridge_family.hpp"
#include "tablegen/yade_export.hpp"
#include "tests/cli_runner.hpp"
#include "tests/reference_meridian.hpp"

namespace {

namespace fs = std::filesystem;
using munsat::tablegen::BridgeFamily;
using munsat::tablegen::BridgeParameters;
using munsat::tablegen::SolverAccuracy;
using munsat::tablegen::YadeExportSpec;
constexpr double deg = std::numbers::pi / 180.0;

// As YADE's Tableau/TableauD: r, n_D, then per block "n <ignored to end of line>" and n x 8 numbers.
struct Block {
  long declared = 0;
  std::vector<std::array<double, 8>> rows;
};
struct ReadFile {
  double r = 0;
  long n_d = 0;
  std::vector<Block> blocks;
  bool trailing = false;
};

ReadFile read_like_yade(const fs::path& p) {
  std::ifstream in(p);
  ReadFile f;
  in >> f.r >> f.n_d;
  for (long b = 0; b < f.n_d && in; ++b) {
    Block blk;
    in >> blk.declared;
    in.ignore(200, '\n');
    for (long i = 0; i < blk.declared && in; ++i) {
      std::array<double, 8> row{};
      for (double& x : row) in >> x;
      if (in) blk.rows.push_back(row);
    }
    f.blocks.push_back(blk);
  }
  std::string extra;
  f.trailing = static_cast<bool>(in >> extra);
  return f;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / name;
  fs::remove_all(d);
  return d;
}

YadeExportSpec small_spec() {
  YadeExportSpec s;
  s.theta_deg = 20.0;
  s.r_values = {1.0, 2.5};
  s.ustar_min = 0.5;
  s.ustar_max = 200.0;
  s.n_ustar = 6;
  s.n_gap = 7;
  return s;
}

double rel(double a, double b) { return std::fabs(a - b) / std::max(std::fabs(b), 1e-300); }

TEST(YadeExport, FileNamesAreYadesOwn) {
  EXPECT_EQ(munsat::tablegen::yade_file_name(1.0), "M(r=1)");
  EXPECT_EQ(munsat::tablegen::yade_file_name(1.1), "M(r=1.1)");
  EXPECT_EQ(munsat::tablegen::yade_file_name(1.25), "M(r=1.25)");
  EXPECT_EQ(munsat::tablegen::yade_file_name(10.0), "M(r=10)");
}

TEST(YadeExport, StructureAndEveryRowAgainstAFreshSolve) {
  const YadeExportSpec spec = small_spec();
  const fs::path dir = fresh_dir("yade_export_structure");
  const auto report = munsat::tablegen::export_yade(spec, dir);
  ASSERT_EQ(report.files.size(), 2u);
  // The suction grid, built here independently: 0, then geometric.
  std::vector<double> u{0.0};
  for (int k = 0; k < spec.n_ustar; ++k)
    u.push_back(spec.ustar_min * std::pow(spec.ustar_max / spec.ustar_min, double(k) / (spec.n_ustar - 1)));
  const SolverAccuracy tight{1e-12};
  double worst = 0.0;
  for (double r : spec.r_values) {
    const fs::path p = dir / (r == 1.0 ? "M(r=1)" : "M(r=2.5)");
    ASSERT_TRUE(fs::exists(p)) << p;
    const ReadFile f = read_like_yade(p);
    EXPECT_EQ(f.r, r);
    EXPECT_FALSE(f.trailing);
    ASSERT_EQ(f.n_d, spec.n_gap) << "every block of this grid holds bridges";
    ASSERT_EQ(long(f.blocks.size()), f.n_d);

    std::vector<BridgeFamily> fam;
    double dmax = 0.0;
    for (double us : u) {
      fam.emplace_back(BridgeParameters{r, spec.theta_deg, us}, tight);
      dmax = std::max(dmax, fam.back().rupture_gap());
    }
    EXPECT_NEAR(dmax, fam.front().rupture_gap(), 1e-12) << "d_rupt is largest at u* = 0";
    for (long b = 0; b < f.n_d; ++b) {
      const Block& blk = f.blocks[b];
      ASSERT_EQ(long(blk.rows.size()), blk.declared) << "block " << b;
      ASSERT_GE(blk.declared, 1);
      const double d = blk.rows.front()[0];
      EXPECT_NEAR(d, dmax * double(b) / (spec.n_gap - 1), 1e-9 * dmax) << "linear distances, block " << b;
      if (b == 0) {
        EXPECT_EQ(d, 0.0);
      }
      if (b > 0) {
        EXPECT_GT(d, f.blocks[b - 1].rows.front()[0]);
      }
      // Rows: the prefix of the u* grid whose families have a stable bridge at d.
      size_t expected = 0;
      while (expected < u.size() && d <= fam[expected].rupture_gap() * (1 + 1e-9) && d >= fam[expected].min_gap())
        ++expected;
      EXPECT_EQ(blk.rows.size(), expected) << "r " << r << " block " << b << " d " << d;
      for (size_t j = 0; j < blk.rows.size(); ++j) {
        const auto& w = blk.rows[j];
        EXPECT_EQ(w[0], d) << "one distance per block";
        EXPECT_NEAR(w[1], u[j], 1e-12 * std::max(1.0, u[j]));
        if (j > 0) {
          EXPECT_GT(w[1], blk.rows[j - 1][1]) << "u* increasing";
          EXPECT_LT(w[2], blk.rows[j - 1][2]) << "V* falls with u* at fixed d*";
        }
        auto bp = (b == f.n_d - 1 && j == 0) ? std::optional(fam[j].rupture_bridge()) : fam[j].stable_at_gap(d);
        ASSERT_TRUE(bp.has_value()) << "r " << r << " d " << d << " u* " << u[j];
        const std::array<double, 6> want{bp->volume, bp->force, bp->delta1_deg, bp->delta2_deg,
                                         bp->area - bp->mu_Saw.transverse, bp->area - bp->mu_Saw.axial};
        for (int c = 0; c < 6; ++c) {
          worst = std::max(worst, rel(w[2 + c], want[c]));
          EXPECT_LT(rel(w[2 + c], want[c]), 2e-8) << "column " << 2 + c << " r " << r << " d " << d << " u* " << u[j];
        }
        EXPECT_NEAR(w[6] * 2 + w[7], bp->area, 1e-9 * bp->area) << "A = 2 nn11 + nn33";
      }
      if (b > 0) {
        EXPECT_LE(blk.rows.size(), f.blocks[b - 1].rows.size()) << "fewer bridges further apart";
      }
    }
  }
  std::printf("worst relative deviation from a rel_tol 1e-12 solve: %.3g\n", worst);
}

TEST(YadeExport, RowsMatchTheIndependentReferenceMeridian) {
  YadeExportSpec spec = small_spec();
  spec.r_values = {2.5};
  const fs::path dir = fresh_dir("yade_export_reference");
  munsat::tablegen::export_yade(spec, dir);
  const ReadFile f = read_like_yade(dir / "M(r=2.5)");
  ASSERT_EQ(long(f.blocks.size()), spec.n_gap);
  const double d1_hi = (90.0 - spec.theta_deg) * deg;
  int checked = 0;
  for (long b : {1L, 3L, 5L}) {
    for (size_t j : {size_t(1), size_t(3)}) {
      if (j >= f.blocks[b].rows.size()) continue;
      const auto& w = f.blocks[b].rows[j];
      if (w[4] > 65.0) continue;  // the reference searches delta1 < 90 - theta
      const munsat::reference::ReferenceFamily ref(2.5, spec.theta_deg, w[1]);
      const double d1r = ref.rupture_delta1(d1_hi);
      const auto q = ref.at_delta1(ref.stable_delta1_at_gap(w[0], d1r, d1_hi));
      EXPECT_LT(rel(w[2], q.volume), 1e-8) << b << " " << j;
      EXPECT_LT(rel(w[3], q.force), 1e-8) << b << " " << j;
      EXPECT_LT(rel(w[4], q.delta1 / deg), 1e-8) << b << " " << j;
      EXPECT_LT(rel(w[5], q.delta2 / deg), 1e-8) << b << " " << j;
      EXPECT_LT(rel(w[6], q.nn_tr), 1e-8) << b << " " << j;
      EXPECT_LT(rel(w[7], q.nn_ax), 1e-8) << b << " " << j;
      ++checked;
    }
  }
  EXPECT_GE(checked, 4);
}

using munsat::testing::slurp;

TEST(YadeExport, IdenticalForAnyThreadCountAndNoTemporariesLeft) {
  YadeExportSpec spec = small_spec();
  spec.r_values = {1.5};
  spec.threads = 1;
  const fs::path d1 = fresh_dir("yade_export_t1"), d2 = fresh_dir("yade_export_t2");
  munsat::tablegen::export_yade(spec, d1);
  spec.threads = 2;
  munsat::tablegen::export_yade(spec, d2);
  const std::string a = slurp(d1 / "M(r=1.5)"), b = slurp(d2 / "M(r=1.5)");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  long entries = 0;
  for (const auto& e : fs::directory_iterator(d2)) {
    ++entries;
    EXPECT_EQ(e.path().filename().string(), "M(r=1.5)");
  }
  EXPECT_EQ(entries, 1);
}

TEST(YadeExport, ParserReadsWhatWasWrittenAndRejectsTruncatedFiles) {
  YadeExportSpec spec = small_spec();
  spec.r_values = {1.0};
  const fs::path dir = fresh_dir("yade_export_parse");
  munsat::tablegen::export_yade(spec, dir);
  const ReadFile mine = read_like_yade(dir / "M(r=1)");
  const auto parsed = munsat::tablegen::parse_yade_file(dir / "M(r=1)");
  ASSERT_EQ(long(parsed.blocks.size()), mine.n_d);
  for (size_t b = 0; b < parsed.blocks.size(); ++b) {
    ASSERT_EQ(parsed.blocks[b].size(), mine.blocks[b].rows.size());
    for (size_t j = 0; j < parsed.blocks[b].size(); ++j) {
      EXPECT_EQ(parsed.blocks[b][j].force, mine.blocks[b].rows[j][3]);
      EXPECT_EQ(parsed.blocks[b][j].nn33, mine.blocks[b].rows[j][7]);
    }
  }
  const std::string text = slurp(dir / "M(r=1)");
  std::ofstream(dir / "truncated") << text.substr(0, text.size() / 2);
  EXPECT_THROW(munsat::tablegen::parse_yade_file(dir / "truncated"), munsat::FileFormatError);
}

using RunResult = munsat::testing::CliResult;

RunResult run(const std::string& arguments) {
  return munsat::testing::run_cli(MUNSAT_BINARY_DIR "/tablegen/munsat-tablegen", arguments);
}

TEST(YadeExportCli, WritesTheFilesAndListsThem) {
  const fs::path dir = fresh_dir("yade_export_cli");
  const RunResult r = run("export-yade --theta 10 --out-dir " + dir.string() +
                          " --r 1,1.25 --ustar-min 1 --ustar-max 100 --n-ustar 3 --n-gap 4 --threads 2");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.out.find("M(r=1)"), std::string::npos);
  EXPECT_NE(r.out.find("M(r=1.25)"), std::string::npos);
  const ReadFile f = read_like_yade(dir / "M(r=1.25)");
  EXPECT_EQ(f.r, 1.25);
  EXPECT_EQ(f.n_d, 4);
  EXPECT_NE(r.err.find("export-yade"), std::string::npos) << "progress on stderr";
}

TEST(YadeExportCli, BadOptionsExit2NamingTheKey) {
  const fs::path dir = fresh_dir("yade_export_bad");
  const std::string ok = " --r 1 --n-ustar 3 --n-gap 3 --ustar-min 1 --ustar-max 10";
  const fs::path file = fs::path(::testing::TempDir()) / "yade_export_a_file";
  std::ofstream(file) << "x";
  const std::vector<std::pair<std::string, std::string>> cases{
      {"--theta 90 --out-dir " + dir.string() + ok, "--theta"},
      {"--theta -1 --out-dir " + dir.string() + ok, "--theta"},
      {"--theta 0 --out-dir " + dir.string() + " --r 0.5 --n-ustar 3 --n-gap 3", "--r"},
      {"--theta 0 --out-dir " + dir.string() + " --r 1 --n-ustar 1", "--n-ustar"},
      {"--theta 0 --out-dir " + dir.string() + " --r 1 --n-gap 1", "--n-gap"},
      {"--theta 0 --out-dir " + dir.string() + " --r 1 --ustar-min 0", "--ustar-min"},
      {"--theta 0 --out-dir " + dir.string() + " --r 1 --ustar-min 10 --ustar-max 5", "--ustar-max"},
      {"--theta 0 --out-dir " + dir.string() + ok + " --rel-tol 1", "--rel-tol"},
      {"--theta 0 --out-dir " + (file / "sub").string() + ok, "--out-dir"},
      {"--theta 0 --out-dir " + file.string() + ok, "--out-dir"},
  };
  for (const auto& [args, key] : cases) {
    const RunResult r = run("export-yade " + args);
    EXPECT_EQ(r.exit_status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(key), std::string::npos) << args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "M(r=1)")) << "nothing written on bad input";
}

}  // namespace
