// The output registry and the checkpoint field list: the CSV header, the HDF5 datasets and the
// documented column table (runtime/README.md) are one list; CSV and HDF5 rows hold the same numbers
// column by column; a checkpoint read back and written again is the same file, byte for byte, and
// a run resumed from it ends as the uninterrupted one; VTK frames of a wet scene carry the bridges
// at a gap with the force the kernel applied.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "common/input_error.hpp"
#include "runtime/checkpoint.hpp"
#include "runtime/output_columns.hpp"
#include "runtime/runner.hpp"
#include "runtime/scene.hpp"
#include "tablegen/bridge_family.hpp"
#include "tests/test_files.hpp"
#include "tests/wet_test_support.hpp"

using namespace munsat;
using namespace munsat::runtime;
namespace fs = std::filesystem;
using munsat::testing::slurp;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("munsat_test_runtime_output_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

RunOptions quiet() {
  RunOptions o;
  o.quiet = true;
  o.threads = 1;
  return o;
}

// The wet packing of wet_test::packing_scene with a short shear, every output kind written in dir.
Scene wet_scene(const fs::path& dir, std::vector<std::string> overrides = {}) {
  const std::string shear = "[[stage]]\ntype = \"strain_path\"\nR = 1.0\nrate = 20.0\ntarget = 0.002\n";
  std::vector<std::string> ov = {"output.dir=\"" + dir.string() + "\"", "output.csv=\"ts.csv\"", "output.hdf5=\"ts.h5\"",
                                 "output.every=50", "output.vtk_every=200", "output.checkpoint=\"ck.bin\""};
  ov.insert(ov.end(), overrides.begin(), overrides.end());
  return parse_scene(wet_test::packing_scene(shear, true, 300), "wet", ov);
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> v;
  std::stringstream s(line);
  std::string x;
  while (std::getline(s, x, sep)) v.push_back(x);
  return v;
}

std::vector<std::string> lines_of(const std::string& text) { return split(text, '\n'); }

// The names of /timeseries in an HDF5 file and the last value of each.
std::map<std::string, double> hdf5_last_row(const fs::path& file) {
  std::map<std::string, double> out;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  const hid_t g = H5Gopen2(f, "timeseries", H5P_DEFAULT);
  H5G_info_t info;
  H5Gget_info(g, &info);
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    char name[256];
    H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, name, sizeof name, H5P_DEFAULT);
    const hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    const hid_t sp = H5Dget_space(d);
    hsize_t rows = 0;
    H5Sget_simple_extent_dims(sp, &rows, nullptr);
    std::vector<double> v(rows);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    out[name] = v.empty() ? std::nan("") : v.back();
    H5Sclose(sp);
    H5Dclose(d);
  }
  H5Gclose(g);
  H5Fclose(f);
  return out;
}

const fs::path& wet_run_dir() {
  static const fs::path d = [] {
    const fs::path dir = fresh_dir("wet");
    Runner r(wet_scene(dir), quiet());
    r.run();
    return dir;
  }();
  return d;
}

// Two spheres of radius R at surface gap `gap` along x in a cubic cell of edge L; a wet stage forms
// the bridge at a distance and runs no step; a VTK frame at step 0 and one at the end.
std::string fmt_two_spheres(const fs::path& dir, double R, double gap, double L) {
  std::ostringstream s;
  s.precision(17);
  s << "[material]\nsurface_tension = 0.073\ntable = \"" << wet_test::table_path() << "\"\n"
    << "[particles]\npositions = [[" << 0.3 * L << ", " << 0.5 * L << ", " << 0.5 * L << ", " << R << "], ["
    << 0.3 * L + 2 * R + gap << ", " << 0.5 * L << ", " << 0.5 * L << ", " << R << "]]\n"
    << "[cell]\nsize = [" << L << ", " << L << ", " << L << "]\n"
    << "[output]\ndir = \"" << dir.string() << "\"\ncsv = \"\"\ncheckpoint = \"\"\nvtk_every = 1\n"
    << "progress_interval = 0\n"
    << "[[stage]]\ntype = \"wet\"\nu_c = " << wet_test::kUc << "\nform_distant = true\nmax_steps = 0\n";
  return s.str();
}

}  // namespace

// The documented table is the registry's: regenerate it from column_table_markdown() when a
// column changes (the failure message prints it).
TEST(RuntimeOutput, ReadmeColumnTableIsTheRegistry) {
  const std::string readme = slurp(fs::path(MUNSAT_SOURCE_DIR) / "runtime" / "README.md");
  const std::string begin = "<!-- output columns: begin -->\n", end = "<!-- output columns: end -->";
  const auto b = readme.find(begin), e = readme.find(end);
  ASSERT_NE(b, std::string::npos) << "runtime/README.md lacks the marker " << begin;
  ASSERT_NE(e, std::string::npos);
  EXPECT_EQ(readme.substr(b + begin.size(), e - b - begin.size()), column_table_markdown())
      << "runtime/README.md's column table should read:\n" << column_table_markdown();
}

TEST(RuntimeOutput, RegistryNamesAreUniqueAndCarryUnits) {
  std::set<std::string> names;
  for (const auto& c : output_columns()) {
    EXPECT_TRUE(names.insert(c.name).second) << "duplicate column " << c.name;
    EXPECT_FALSE(c.meaning.empty()) << c.name;
    // a dimensional column says its unit in its name (the CSV is read without the docs)
    if (c.unit != "-") {
      const std::string suffix = "_" + c.unit;
      EXPECT_TRUE(c.name.size() > suffix.size() && c.name.ends_with(suffix)) << c.name << " [" << c.unit << "]";
    }
  }
  EXPECT_EQ(hdf5_columns(false).size() + 1, split(csv_header(false), ',').size()) << "stage_type is CSV only";
}

// What a wet run wrote: the CSV header is csv_header(true), the HDF5 datasets are hdf5_columns(true),
// and the last CSV row and the last HDF5 row agree column by column (to the CSV's 10 or 12 digits).
TEST(RuntimeOutput, CsvHeaderHdf5ColumnsAndRowsAgree) {
  const fs::path d = wet_run_dir();
  const auto csv = lines_of(slurp(d / "ts.csv"));
  ASSERT_GE(csv.size(), 3u);
  EXPECT_EQ(csv.front(), csv_header(true));
  const auto header = split(csv.front(), ',');
  const auto last = split(csv.back(), ',');
  ASSERT_EQ(header.size(), last.size());
  const auto h5 = hdf5_last_row(d / "ts.h5");
  const auto cols = hdf5_columns(true);
  EXPECT_EQ(std::set<std::string>(cols.begin(), cols.end()).size(), h5.size());
  for (const auto& c : cols) EXPECT_TRUE(h5.count(c)) << "no dataset /timeseries/" << c;
  int compared = 0;
  for (std::size_t k = 0; k < header.size(); ++k) {
    if (header[k] == "stage_type") {
      EXPECT_FALSE(h5.count("stage_type"));
      EXPECT_EQ(last[k], "strain_path");
      continue;
    }
    ASSERT_TRUE(h5.count(header[k])) << header[k];
    const double a = std::stod(last[k]), b = h5.at(header[k]);
    if (std::isnan(b)) {  // a column the scene does not ask for (coordination_near): NaN in both
      EXPECT_TRUE(std::isnan(a)) << header[k] << ": CSV " << last[k] << ", HDF5 NaN";
      ++compared;
      continue;
    }
    EXPECT_LE(std::abs(a - b), 1e-9 * std::abs(b) + 1e-300) << header[k] << ": CSV " << last[k] << ", HDF5 " << b;
    ++compared;
  }
  EXPECT_EQ(compared, static_cast<int>(cols.size()));
  // the wet columns are there and live: bridges exist and n_bridges says how many
  const auto nb = std::find(header.begin(), header.end(), "n_bridges") - header.begin();
  EXPECT_GT(std::stod(last[static_cast<std::size_t>(nb)]), 0.0);
}

// One field list for both directions: a checkpoint read into a fresh runner and written again is
// the same file (dry: mid-compaction; wet: mid-shear with bridges at a gap), and a resume from it
// ends with the uninterrupted run's checkpoint and time series.
TEST(RuntimeOutput, CheckpointRoundTripIsBitwise) {
  const fs::path d = fresh_dir("roundtrip");
  for (const bool wet : {false, true}) {
    const fs::path sub = d / (wet ? "wet" : "dry");
    fs::create_directories(sub);
    std::vector<std::string> ov = {"output.vtk_every=0", "output.hdf5=\"\""};
    if (!wet) ov.push_back("stage.2.skip=true");
    RunOptions o = quiet();
    o.stop_after = wet ? 0 : 700;
    if (wet) {  // a step inside the shear: the full run's length minus 40
      Runner full(wet_scene(sub, ov), quiet());
      full.run();
      fs::rename(sub / "ck.bin", sub / "full.bin");
      fs::rename(sub / "ts.csv", sub / "full.csv");
      o.stop_after = full.eng.step - 40;
    }
    Runner part(wet_scene(sub, ov), o);
    ASSERT_EQ(part.run(), 1);
    auto back = Runner::from_checkpoint((sub / "ck.bin").string(), {}, quiet());
    back->write_checkpoint((sub / "again.bin").string());
    EXPECT_EQ(slurp(sub / "ck.bin"), slurp(sub / "again.bin")) << (wet ? "wet" : "dry");
    if (wet) {
      std::int64_t at_gap = 0;
      for (std::size_t k = 0; k < back->eng.pairs.size(); ++k)
        at_gap += back->eng.pairs.bridge[k] && !back->eng.pairs.touching[k];
      EXPECT_GT(at_gap, 0) << "the wet checkpoint should hold bridges at a gap";
      back->run();
      EXPECT_EQ(slurp(sub / "full.bin"), slurp(sub / "ck.bin")) << "resumed run's final checkpoint";
      EXPECT_EQ(slurp(sub / "full.csv"), slurp(sub / "ts.csv")) << "resumed run's time series";
    }
  }
}

TEST(RuntimeOutput, TruncatedCheckpointIsRejected) {
  const fs::path d = fresh_dir("truncated");
  RunOptions o = quiet();
  o.stop_after = 100;
  Runner r(wet_scene(d, {"output.vtk_every=0", "output.hdf5=\"\"", "stage.2.skip=true"}), o);
  ASSERT_EQ(r.run(), 1);
  const std::string full = slurp(d / "ck.bin");
  for (const std::size_t cut : {full.size() - 1, full.size() - 9, full.size() / 2}) {
    std::ofstream(d / "cut.bin", std::ios::binary).write(full.data(), static_cast<std::streamsize>(cut));
    EXPECT_THROW(Runner::from_checkpoint((d / "cut.bin").string(), {}, quiet()), FileFormatError) << cut;
  }
}

// Wet VTK frames of a packing: bridges_NNNNNN.vtu lists every bridge at a gap (the count of the
// final state) and the per-particle capillary forces balance (Newton's third law).
TEST(RuntimeOutput, WetVtkFramesCarryBridgesAndCapillaryForce) {
  const fs::path d = wet_run_dir();
  ASSERT_TRUE(fs::exists(d / "bridges.pvd"));
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename().string().starts_with("bridges_")) frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.size(), lines_of(slurp(d / "bridges.pvd")).size() - 5) << "every frame in the collection";
  // the final frame (written after the last step, the state of the final checkpoint)
  const std::string last = slurp(frames.back());
  auto r = Runner::from_checkpoint((d / "ck.bin").string(), {}, quiet());
  const Engine& e = r->eng;
  std::int64_t at_gap = 0;
  for (std::size_t k = 0; k < e.pairs.size(); ++k) at_gap += e.pairs.bridge[k] && !e.pairs.touching[k];
  EXPECT_GT(at_gap, 0);
  const std::regex cells("NumberOfCells=\"([0-9]+)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(last, m, cells));
  EXPECT_EQ(std::stoll(m[1]), at_gap);
  EXPECT_NE(last.find("Name=\"capillary_force\""), std::string::npos);
  EXPECT_NE(last.find("Name=\"gap\""), std::string::npos);
  // particles: capillary_force per sphere
  std::string pframe = frames.back().filename().string();
  pframe.replace(0, std::string("bridges").size(), "particles");
  const std::string pt = slurp(d / pframe);
  const auto array = [&](const std::string& name) {
    const std::string tag = "Name=\"" + name + "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    const auto b = pt.find(tag);
    EXPECT_NE(b, std::string::npos) << name;
    std::istringstream s(pt.substr(b + tag.size()));
    std::vector<Vec3> v(e.size());
    for (auto& x : v) s >> x[0] >> x[1] >> x[2];
    return v;
  };
  const std::vector<Vec3> fcap = array("capillary_force");
  Vec3 sum = Vec3::Zero();
  double scale = 0.0;
  for (const Vec3& f : fcap) { sum += f; scale = std::max(scale, f.norm()); }
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(sum.norm(), 1e-7 * scale * static_cast<double>(fcap.size())) << "capillary forces do not balance";
}

// Two spheres at a gap joined by a bridge (formed at a distance): the bridges frame holds that one
// bridge with the force of the direct Laplace-Young solve (BridgeFamily, 2 pi gamma R2 F*) within
// the small test table's interpolation error, and the particles frame gives each sphere that
// force, equal to the total force the kernel put on it (no contact).
TEST(RuntimeOutput, VtkBridgeForceAtAGapEqualsTheDirectSolve) {
  const fs::path d = fresh_dir("two_spheres");
  const double R = 12.5e-6, gap = 0.02 * R, L = 20 * R;
  const std::string text = fmt_two_spheres(d, R, gap, L);
  Runner r(parse_scene(text, "two spheres", {}), quiet());
  r.run();
  const std::string b = slurp(d / "bridges_000001.vtu");
  const auto after = [&](const std::string& s, const std::string& tag) {
    const auto k = s.find(tag);
    EXPECT_NE(k, std::string::npos) << tag;
    return std::istringstream(s.substr(k + tag.size()));
  };
  EXPECT_NE(b.find("NumberOfCells=\"1\""), std::string::npos);
  double F = 0.0, g = 0.0;
  after(b, "Name=\"capillary_force\" format=\"ascii\">\n") >> F;
  after(b, "Name=\"gap\" format=\"ascii\">\n") >> g;
  EXPECT_NEAR(g, gap, 1e-6 * gap);
  tablegen::BridgeFamily fam({1.0, 0.0, wet_test::kUc * R / wet_test::kGamma});
  const auto direct = fam.stable_at_gap(gap / R);
  ASSERT_TRUE(direct.has_value());
  const double F_direct = 2.0 * 3.14159265358979323846 * wet_test::kGamma * R * direct->force;
  EXPECT_NEAR(F, F_direct, 1e-4 * F_direct) << "capillary force at a gap";
  const std::string p = slurp(d / "particles_000001.vtu");
  auto fc = after(p, "Name=\"capillary_force\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  auto ft = after(p, "Name=\"force\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (int k = 0; k < 2; ++k) {
    Vec3 a, t;
    fc >> a[0] >> a[1] >> a[2];
    ft >> t[0] >> t[1] >> t[2];
    EXPECT_NEAR(a.norm(), F, 1e-8 * F) << "sphere " << k;
    EXPECT_LT((a - t).norm(), 1e-8 * F) << "sphere " << k << ": capillary force vs the kernel's total";
  }
}
