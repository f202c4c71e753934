// Table files: generation (thread-count independence, no NaN, no leftover .tmp), HDF5 round trip,
// and rejection of bad, foreign and truncated files with errors naming the file and dataset.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "common/exit_status.hpp"
#include "common/input_error.hpp"
#include "common/table_digest.hpp"
#include "common/table_reader.hpp"
#include "tablegen/table_generator.hpp"
#include "tablegen/table_spec.hpp"
#include "tablegen/table_writer.hpp"

namespace fs = std::filesystem;
namespace ts = munsat::table_schema;
using munsat::FileFormatError;
using munsat::TableData;

namespace {

const std::string kSpec = R"(
[material]
name = "test water"
surface_tension = 0.073
theta_deg = [0.0, 30.0]
[grid]
ustar = [2.0, 50.0, 2000.0]
r = [1.0, 4.0]
n_gap = 7
[solver]
rel_tol = 1e-10
)";

fs::path temp_dir() {
  static const fs::path d = fs::temp_directory_path() / ("munsat_test_table_file_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

const TableData& table(int threads = 2) {
  static TableData t1, t2;
  static bool done1 = false, done2 = false;
  munsat::tablegen::GenerateOptions opt;
  opt.progress = false;
  opt.threads = threads;
  munsat::tablegen::GenerateSummary sum;
  const auto spec = munsat::tablegen::parse_table_spec(kSpec, "test");
  if (threads == 1) {
    if (!done1) t1 = munsat::tablegen::generate_table(spec, opt, sum), done1 = true;
    return t1;
  }
  if (!done2) t2 = munsat::tablegen::generate_table(spec, opt, sum), done2 = true;
  return t2;
}

std::string written() {
  static std::string path;
  if (path.empty()) {
    path = (temp_dir() / "good.h5").string();
    munsat::tablegen::write_table(table(), path);
  }
  return path;
}

std::string copy_of_good(const std::string& name) {
  const fs::path p = temp_dir() / name;
  fs::copy_file(written(), p, fs::copy_options::overwrite_existing);
  return p.string();
}

// Expects a FileFormatError whose message contains every needle.
template <class F>
void expect_format_error(F&& f, std::initializer_list<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const FileFormatError& e) {
    for (const auto& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

void with_file(const std::string& path, const std::function<void(hid_t)>& f) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t fid = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(fid, 0);
  f(fid);
  H5Fclose(fid);
  munsat::reseal_table_file(path);  // the edit is what the test checks, not the file checksum
}

void write_string_attr(hid_t obj, const char* name, const std::string& v) {
  H5Adelete(obj, name);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, v.size());
  const hid_t sp = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, name, type, sp, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, type, v.data());
  H5Aclose(a);
  H5Sclose(sp);
  H5Tclose(type);
}

}  // namespace

TEST(TableGenerate, AllPointsSolvedNoNaN) {
  const TableData& t = table();
  EXPECT_EQ(t.n_curves(), 12u);
  for (std::size_t c = 0; c < t.n_curves(); ++c) {
    EXPECT_EQ(t.status[c], int(ts::CurveStatus::kOk));
    EXPECT_GT(t.rupture_gap[c], 0.0);
    EXPECT_EQ(t.min_gap[c], 0.0);
  }
  for (std::size_t p = 0; p < t.valid.size(); ++p) {
    EXPECT_EQ(t.valid[p], 1);
    for (const auto& q : t.bridge) EXPECT_TRUE(std::isfinite(q[p]));
  }
}

TEST(TableGenerate, NodesSitOnTheGapParametrisation) {
  const TableData& t = table();
  for (std::size_t c = 0; c < t.n_curves(); ++c)
    for (std::size_t j = 0; j < t.n_gap(); ++j) {
      const double g = ts::gap_from_s(t.s[j], t.rupture_gap[c], t.min_gap[c]);
      EXPECT_NEAR(t.bridge[ts::kGap][c * t.n_gap() + j], g, 1e-9 * t.rupture_gap[c]) << c << " " << j;
    }
}

TEST(TableGenerate, SDerivativesMatchFiniteDifferencesOfTheNodes) {
  // Independent check of the exact d/ds: a 4th-order difference of the node values (h = 1/6).
  const TableData& t = table();
  const double h = t.s[1] - t.s[0];
  for (std::size_t c = 0; c < t.n_curves(); ++c) {
    const std::size_t j = 3, p = c * t.n_gap() + j;
    const auto& f = t.bridge[ts::kForce];
    const double fd = (f[p - 2] - 8 * f[p - 1] + 8 * f[p + 1] - f[p + 2]) / (12 * h);
    EXPECT_NEAR(t.bridge[ts::kDForceDs][p], fd, 2e-3 * (std::abs(fd) + f[p])) << c;
  }
}

TEST(TableGenerate, ContentDoesNotDependOnThreadCount) {
  const TableData& a = table(1);
  const TableData& b = table(2);
  EXPECT_EQ(a.rupture_gap, b.rupture_gap);
  EXPECT_EQ(a.valid, b.valid);
  for (std::size_t q = 0; q < ts::kNumQuantities; ++q) EXPECT_EQ(a.bridge[q], b.bridge[q]) << ts::kBridgeQuantities[q];
}

TEST(TableFile, RoundTrip) {
  const std::string path = written();
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const TableData& t = table();
  const TableData r = munsat::read_table(path);
  EXPECT_EQ(r.ustar, t.ustar);
  EXPECT_EQ(r.theta_deg, t.theta_deg);
  EXPECT_EQ(r.r, t.r);
  EXPECT_EQ(r.s, t.s);
  EXPECT_EQ(r.rupture_gap, t.rupture_gap);
  EXPECT_EQ(r.min_gap, t.min_gap);
  EXPECT_EQ(r.status, t.status);
  EXPECT_EQ(r.valid, t.valid);
  for (std::size_t q = 0; q < ts::kNumQuantities; ++q) EXPECT_EQ(r.bridge[q], t.bridge[q]);
  EXPECT_EQ(r.meta.material, "test water");
  EXPECT_EQ(r.meta.spec_toml, kSpec);
  EXPECT_DOUBLE_EQ(r.meta.surface_tension, 0.073);
  EXPECT_DOUBLE_EQ(r.meta.rel_tol, 1e-10);
}

TEST(TableFile, HyperslabBlock) {
  const munsat::TableFile f(written());
  const TableData all = f.read_all();
  const TableData b = f.read_block(1, 2, 1, 1, 0, 2);
  ASSERT_EQ(b.n_u(), 2u);
  ASSERT_EQ(b.n_t(), 1u);
  EXPECT_EQ(b.ustar_offset, 1u);
  for (std::size_t iu = 0; iu < 2; ++iu)
    for (std::size_t ir = 0; ir < 2; ++ir)
      for (std::size_t j = 0; j < b.n_gap(); ++j)
        EXPECT_EQ(b.bridge[ts::kForce][b.point_index(iu, 0, ir, j)], all.bridge[ts::kForce][all.point_index(iu + 1, 1, ir, j)]);
}

TEST(TableFile, RejectsMissingForeignAndTruncatedFiles) {
  expect_format_error([] { munsat::TableFile f((temp_dir() / "missing.h5").string()); }, {"missing.h5", "does not exist"});
  const std::string text = (temp_dir() / "text.h5").string();
  std::ofstream(text) << "this is not HDF5\n";
  expect_format_error([&] { munsat::TableFile f(text); }, {"text.h5", "no munsat table header"});
  // Truncated: the first half of a good file.
  const std::string trunc = (temp_dir() / "truncated.h5").string();
  {
    std::ifstream in(written(), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(trunc, std::ios::binary).write(bytes.data(), long(bytes.size() / 2));
  }
  try {
    munsat::TableFile f(trunc);
    (void)f.read_all();
    ADD_FAILURE() << "truncated file accepted";
  } catch (const FileFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated.h5"), std::string::npos) << e.what();
  }
  // A foreign HDF5 file (valid HDF5, no munsat attributes).
  const std::string foreign = (temp_dir() / "foreign.h5").string();
  const hid_t fid = H5Fcreate(foreign.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(fid);
  expect_format_error([&] { munsat::TableFile f(foreign); }, {"foreign.h5", "no munsat table header"});
}

TEST(TableFile, RejectsWrongFormatOrSchemaVersion) {
  const std::string p = copy_of_good("format.h5");
  with_file(p, [](hid_t f) { write_string_attr(f, "format", "something-else"); });
  expect_format_error([&] { munsat::TableFile t(p); }, {"format.h5", "format", "something-else"});
  const std::string q = copy_of_good("version.h5");
  with_file(q, [](hid_t f) {
    const int v = 99;
    H5Adelete(f, "schema_version");
    const hid_t sp = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(f, "schema_version", H5T_NATIVE_INT, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT, &v);
    H5Aclose(a);
    H5Sclose(sp);
  });
  expect_format_error([&] { munsat::TableFile t(q); }, {"version.h5", "schema_version", "99"});
}

TEST(TableFile, RejectsNaNUnitsShapeAndNonMonotoneAxes) {
  const std::string nan = copy_of_good("nan.h5");
  with_file(nan, [](hid_t f) {
    const hid_t d = H5Dopen2(f, "/bridge/force", H5P_DEFAULT);
    const hid_t sp = H5Dget_space(d);
    const hsize_t start[4] = {1, 0, 1, 3}, count[4] = {1, 1, 1, 1};
    H5Sselect_hyperslab(sp, H5S_SELECT_SET, start, nullptr, count, nullptr);
    const hid_t ms = H5Screate_simple(1, count, nullptr);
    const double v = std::numeric_limits<double>::quiet_NaN();
    H5Dwrite(d, H5T_NATIVE_DOUBLE, ms, sp, H5P_DEFAULT, &v);
    H5Sclose(ms);
    H5Sclose(sp);
    H5Dclose(d);
  });
  expect_format_error([&] { munsat::TableFile t(nan); (void)t.read_all(); }, {"nan.h5", "/bridge/force", "non-finite"});

  const std::string units = copy_of_good("units.h5");
  with_file(units, [](hid_t f) {
    const hid_t d = H5Dopen2(f, "/bridge/volume", H5P_DEFAULT);
    write_string_attr(d, "units", "m^3");
    H5Dclose(d);
  });
  expect_format_error([&] { munsat::TableFile t(units); }, {"units.h5", "/bridge/volume", "m^3", "R2^3"});

  const std::string axis = copy_of_good("axis.h5");
  with_file(axis, [](hid_t f) {
    const hid_t d = H5Dopen2(f, "/axes/ustar", H5P_DEFAULT);
    const double v[3] = {2.0, 50.0, 40.0};
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    H5Dclose(d);
  });
  expect_format_error([&] { munsat::TableFile t(axis); }, {"axis.h5", "/axes/ustar", "not strictly increasing"});

  const std::string shape = copy_of_good("shape.h5");
  with_file(shape, [](hid_t f) {
    H5Ldelete(f, "/bridge/area", H5P_DEFAULT);
    const hsize_t dims[2] = {3, 4};
    const hid_t sp = H5Screate_simple(2, dims, nullptr);
    const hid_t d = H5Dcreate2(f, "/bridge/area", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(d);
    H5Sclose(sp);
  });
  expect_format_error([&] { munsat::TableFile t(shape); }, {"shape.h5", "/bridge/area", "shape"});

  const std::string missing = copy_of_good("missing_ds.h5");
  with_file(missing, [](hid_t f) { H5Ldelete(f, "/curve/rupture_gap", H5P_DEFAULT); });
  expect_format_error([&] { munsat::TableFile t(missing); }, {"missing_ds.h5", "/curve/rupture_gap", "missing"});
}

TEST(TableFile, WriteGoesThroughTmpAndRename) {
  const std::string p = (temp_dir() / "renamed.h5").string();
  munsat::tablegen::write_table(table(), p);
  EXPECT_TRUE(fs::exists(p));
  EXPECT_FALSE(fs::exists(p + ".tmp"));
  EXPECT_THROW(munsat::tablegen::write_table(table(), "/nonexistent-dir/x.h5"), munsat::IoError);
  EXPECT_FALSE(fs::exists("/nonexistent-dir/x.h5"));
}

TEST(TableGenerate, FoldSlopeMatchesAForwardDifferenceOfTheNodes) {
  // d F*/ds and d V*/ds at s = 0 (the fold) come from the fold's second difference of the gap;
  // independent check: a 5-point forward difference (O(h^4)) of the values at s = 0, h, ..., 4h,
  // h = 0.01 (truncation and the values' 1e-10 noise both below 1e-6 relative here; the 3-point
  // difference converges as h^2 to the same slope). The tiny bridge (u* 5000, theta 64 deg:
  // filling angle 0.14 deg at the fold) is where a step fixed in radians (1e-4) errs by 1e-3.
  for (const munsat::tablegen::BridgeParameters par :
       {munsat::tablegen::BridgeParameters{1.0, 64.0, 5000.0}, munsat::tablegen::BridgeParameters{1.5, 20.0, 10.0},
        munsat::tablegen::BridgeParameters{10.0, 0.0, 1.0}}) {
    const double h = 0.01;
    const std::vector<double> s{0.0, h, 2 * h, 3 * h, 4 * h, 1.0};
    const auto c = munsat::tablegen::solve_curve(par, 1e-10, s, {});
    ASSERT_TRUE(c.problem.empty()) << c.problem;
    for (const auto& [q, dq] : {std::pair{ts::kForce, ts::kDForceDs}, std::pair{ts::kVolume, ts::kDVolumeDs}}) {
      const double fd = (-25 * c.value(0, q) + 48 * c.value(1, q) - 36 * c.value(2, q) + 16 * c.value(3, q) -
                         3 * c.value(4, q)) / (12 * h);
      EXPECT_NEAR(c.value(0, dq), fd, 5e-6 * std::abs(fd)) << "u* " << par.ustar << " theta " << par.theta_deg << " q " << q;
    }
  }
}
