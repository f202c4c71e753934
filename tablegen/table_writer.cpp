#include "tablegen/table_writer.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/exit_status.hpp"

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "common/table_digest.hpp"
#include "common/table_hdf5.hpp"

namespace munsat::tablegen {

namespace ts = table_schema;
using h5::Handle;

void check_output_writable(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) throw InputError("--out", "\"\"", "a file path ending in .h5");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError("--out", path, "is a directory; give a file path");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw InputError("--out", path, "its directory " + parent.string() + " does not exist");
  const std::string tmp = temporary_path_for(path);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError("--out", path, "cannot be written (permission?): could not create " + tmp);
  }
  fs::remove(tmp, ec);
}

namespace {

// The file is built in memory (HDF5 core driver, no backing store): every disk write is then ours,
// checked, and an HDF5 error leaves nothing open on disk. A failure here is an HDF5 error in memory.
[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw std::runtime_error("building " + file + " in memory: " + what);
}

template <class T>
void write_dataset(hid_t fid, const std::string& file, std::string_view name, hid_t mem_type, hid_t file_type,
                   const std::vector<hsize_t>& dims, const std::vector<T>& data, std::string_view units) {
  std::size_t n = 1;
  for (auto d : dims) n *= d;
  if (data.size() != n) fail(file, std::string(name) + ": size mismatch");
  Handle space(H5Screate_simple(int(dims.size()), dims.data(), nullptr));
  Handle d(H5Dcreate2(fid, std::string(name).c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!d.ok()) fail(file, "cannot create dataset " + std::string(name));
  if (n > 0 && H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    fail(file, "cannot write dataset " + std::string(name));
  h5::write_string_attribute(d.get(), std::string(ts::kAttrUnits), std::string(units));
}

std::string joined(const auto& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + std::string(n);
  return out;
}

void write_certificate(hid_t fid, const std::string& file, const TableData& t) {
  namespace cf = certificate;
  const TableCertificate& c = t.cert;
  Handle grp(H5Gcreate2(fid, std::string(ts::kCertificateGroup).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!grp.ok()) fail(file, "cannot create group /certificate");
  h5::write_string_attribute(grp.get(), "scheme", c.scheme);
  h5::write_string_attribute(grp.get(), "axes", joined(cf::kAxisNames));
  h5::write_string_attribute(grp.get(), "quantities", joined(cf::kQuantityNames));
  std::string band;
  for (double rho : cf::kFoldBand) band += (band.empty() ? "" : ",") + fmt::format("{}", rho);
  h5::write_string_attribute(grp.get(), "fold_band_rho", band);
  h5::write_string_attribute(grp.get(), "error_measure", std::string(ts::kCertificateMeasureText));
  h5::write_double_attribute(grp.get(), "tolerance", c.tolerance);
  h5::write_string_attribute(grp.get(), "tolerance_quantities", joined(c.tolerance_quantities));
  h5::write_int_attribute(grp.get(), "converged", c.converged ? 1 : 0);
  const hid_t dbl = H5T_IEEE_F64LE;
  const hsize_t na = cf::kNumAxes, nq = cf::kNumQuantities;
  std::vector<double> worst, rms, bound;
  for (std::size_t a = 0; a < na; ++a)
    for (std::size_t q = 0; q < nq; ++q) worst.push_back(c.worst[a][q]), rms.push_back(c.rms[a][q]);
  for (double b : c.bound()) bound.push_back(b);
  const std::vector<double> points(c.points.begin(), c.points.end());
  const std::string g(ts::kCertificateGroup);
  write_dataset(fid, file, g + "/worst", H5T_NATIVE_DOUBLE, dbl, {na, nq}, worst, "1");
  write_dataset(fid, file, g + "/rms", H5T_NATIVE_DOUBLE, dbl, {na, nq}, rms, "1");
  write_dataset(fid, file, g + "/points", H5T_NATIVE_DOUBLE, dbl, {na}, points, "1");
  write_dataset(fid, file, g + "/bound", H5T_NATIVE_DOUBLE, dbl, {nq}, bound, "1");
  const auto dims = ts::certificate_cell_dims(t.n_u(), t.n_t(), t.n_r());
  for (std::size_t a = 0; a < na; ++a)
    write_dataset(fid, file, g + "/cells_" + std::string(cf::kAxisNames[a]), H5T_NATIVE_DOUBLE, dbl,
                  std::vector<hsize_t>(dims[a].begin(), dims[a].end()), c.cells[a], "1");
}

}  // namespace

void write_table(const TableData& t, const std::string& path) {
  h5::silence_errors();
  const std::string& tmp = path;  // the in-memory file's name (messages only)
  std::vector<unsigned char> image;
  {
    Handle f = h5::create_memory_file(tmp);
    const hid_t fid = f.get();
    for (const char* g : {"/axes", "/curve", "/bridge"}) {
      Handle grp(H5Gcreate2(fid, g, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      if (!grp.ok()) fail(tmp, std::string("cannot create group ") + g);
    }
    const auto& m = t.meta;
    h5::write_string_attribute(fid, std::string(ts::kAttrFormat), std::string(ts::kFormatName));
    h5::write_int_attribute(fid, std::string(ts::kAttrSchemaVersion), ts::kSchemaVersion);
    h5::write_string_attribute(fid, std::string(ts::kAttrGeneratorVersion), m.generator_version);
    h5::write_string_attribute(fid, std::string(ts::kAttrScaling), std::string(ts::kScalingText));
    h5::write_string_attribute(fid, std::string(ts::kAttrMaterial), m.material);
    h5::write_double_attribute(fid, std::string(ts::kAttrSurfaceTension), m.surface_tension);
    h5::write_double_attribute(fid, std::string(ts::kAttrRelTolerance), m.rel_tol);
    h5::write_string_attribute(fid, std::string(ts::kAttrSpec), m.spec_toml);
    h5::write_string_attribute(fid, std::string(ts::kAttrGapParametrisation), std::string(ts::kGapParametrisationText));
    h5::write_string_attribute(fid, std::string(ts::kAttrDerivatives), m.derivatives);
    h5::write_double_attribute(fid, std::string(ts::kAttrWorstResidual), m.worst_identity_residual);

    const hid_t dbl = H5T_IEEE_F64LE;
    write_dataset(fid, tmp, ts::kAxisUstar, H5T_NATIVE_DOUBLE, dbl, {t.n_u()}, t.ustar, ts::kUnitsUstar);
    write_dataset(fid, tmp, ts::kAxisTheta, H5T_NATIVE_DOUBLE, dbl, {t.n_t()}, t.theta_deg, ts::kUnitsTheta);
    write_dataset(fid, tmp, ts::kAxisRatio, H5T_NATIVE_DOUBLE, dbl, {t.n_r()}, t.r, ts::kUnitsRatio);
    write_dataset(fid, tmp, ts::kAxisS, H5T_NATIVE_DOUBLE, dbl, {t.n_gap()}, t.s, ts::kUnitsS);
    const std::vector<hsize_t> cdims{t.n_u(), t.n_t(), t.n_r()}, bdims{t.n_u(), t.n_t(), t.n_r(), t.n_gap()};
    write_dataset(fid, tmp, ts::kCurveRupture, H5T_NATIVE_DOUBLE, dbl, cdims, t.rupture_gap, ts::kUnitsCurveGap);
    write_dataset(fid, tmp, ts::kCurveMinGap, H5T_NATIVE_DOUBLE, dbl, cdims, t.min_gap, ts::kUnitsCurveGap);
    write_dataset(fid, tmp, ts::kCurveStatus, H5T_NATIVE_INT32, H5T_STD_I32LE, cdims, t.status, ts::kUnitsStatus);
    for (std::size_t q = 0; q < ts::kNumQuantities; ++q)
      write_dataset(fid, tmp, "/bridge/" + std::string(ts::kBridgeQuantities[q]), H5T_NATIVE_DOUBLE, dbl, bdims,
                    t.bridge[q], ts::kUnits[q]);
    write_dataset(fid, tmp, ts::kBridgeValid, H5T_NATIVE_UINT8, H5T_STD_U8LE, bdims, t.valid, ts::kUnitsValid);
    if (t.cert.present) write_certificate(fid, tmp, t);
    h5::write_string_attribute(fid, std::string(ts::kAttrContentDigest), table_content_digest(fid));
    image = h5::memory_file_image(fid, tmp);
  }
  std::vector<unsigned char> bytes = table_file_header(image);
  bytes.insert(bytes.end(), image.begin(), image.end());
  write_file_atomically(path, bytes);  // IoError naming the file and the system error
}

}  // namespace munsat::tablegen
