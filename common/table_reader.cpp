#include "common/table_reader.hpp"

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "common/table_digest.hpp"
#include "common/table_hdf5.hpp"

namespace munsat {

namespace ts = table_schema;
using h5::Handle;

namespace {

struct Reader {
  const std::string& file;
  hid_t fid;

  [[noreturn]] void fail(const std::string& where, const std::string& problem) const {
    throw FileFormatError(file, where, problem);
  }

  Handle open_dataset(std::string_view name) const {
    const std::string n(name);
    // Check each path component exists (H5Dopen on a missing group would be an opaque error).
    std::size_t pos = 1;
    while ((pos = n.find('/', pos)) != std::string::npos) {
      if (H5Lexists(fid, n.substr(0, pos).c_str(), H5P_DEFAULT) <= 0)
        fail(n, "missing (group " + n.substr(0, pos) + " not found): not a munsat table or an incomplete one");
      ++pos;
    }
    if (H5Lexists(fid, n.c_str(), H5P_DEFAULT) <= 0) fail(n, "dataset missing");
    Handle d(H5Dopen2(fid, n.c_str(), H5P_DEFAULT));
    if (!d.ok()) fail(n, "cannot be opened as a dataset (truncated file?)");
    return d;
  }

  std::vector<hsize_t> shape(hid_t d, std::string_view name) const {
    Handle sp(H5Dget_space(d));
    const int rank = H5Sget_simple_extent_ndims(sp.get());
    if (rank < 0) fail(std::string(name), "unreadable dataspace");
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(sp.get(), dims.data(), nullptr);
    return dims;
  }

  static std::string shape_text(const std::vector<hsize_t>& s) {
    std::string t = "[";
    for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
    return t + "]";
  }

  void check_units(hid_t d, std::string_view name, std::string_view units) const {
    std::string u;
    if (!h5::read_string_attribute(d, std::string(ts::kAttrUnits), u))
      fail(std::string(name), "attribute \"units\" missing (expected \"" + std::string(units) + "\")");
    if (u != units)
      fail(std::string(name), "units are \"" + u + "\", expected \"" + std::string(units) + "\"");
  }

  void check_type(hid_t d, std::string_view name, H5T_class_t cls) const {
    Handle t(H5Dget_type(d));
    if (H5Tget_class(t.get()) != cls)
      fail(std::string(name), cls == H5T_FLOAT ? "not a floating-point dataset" : "not an integer dataset");
  }

  // Reads a dataset of the expected shape (checked) restricted to the box start/count.
  template <class T>
  void read(std::string_view name, hid_t mem_type, H5T_class_t cls, std::string_view units,
            const std::vector<hsize_t>& full_shape, const std::vector<hsize_t>& start,
            const std::vector<hsize_t>& count, std::vector<T>& out) const {
    Handle d = open_dataset(name);
    check_type(d.get(), name, cls);
    const auto dims = shape(d.get(), name);
    if (dims != full_shape)
      fail(std::string(name), "shape " + shape_text(dims) + ", expected " + shape_text(full_shape) +
                                  " (from the axes)");
    check_units(d.get(), name, units);
    std::size_t n = 1;
    for (auto c : count) n *= c;
    out.assign(n, T{});
    Handle fsp(H5Dget_space(d.get()));
    if (H5Sselect_hyperslab(fsp.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0)
      fail(std::string(name), "cannot select hyperslab");
    Handle msp(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr));
    if (n > 0 && H5Dread(d.get(), mem_type, msp.get(), fsp.get(), H5P_DEFAULT, out.data()) < 0)
      fail(std::string(name), "read failed (truncated or corrupt file)");
  }

  void check_finite(std::string_view name, const std::vector<double>& v) const {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i])) fail(std::string(name), fmt::format("non-finite value {} at element {}", v[i], i));
  }

  std::vector<double> read_axis(std::string_view name, std::string_view units) const {
    Handle d = open_dataset(name);
    const auto dims = shape(d.get(), name);
    if (dims.size() != 1) fail(std::string(name), "axis must be 1-D, shape is " + shape_text(dims));
    if (dims[0] < 1) fail(std::string(name), "empty axis");
    std::vector<double> v;
    read<double>(name, H5T_NATIVE_DOUBLE, H5T_FLOAT, units, dims, {0}, dims, v);
    check_finite(name, v);
    for (std::size_t i = 1; i < v.size(); ++i)
      if (!(v[i] > v[i - 1]))
        fail(std::string(name), fmt::format("not strictly increasing: element {} = {} after {}", i, v[i], v[i - 1]));
    return v;
  }
};

}  // namespace

TableFile::TableFile(const std::string& path) : path_(path) {
  h5::silence_errors();
  if (!std::filesystem::exists(path)) throw FileFormatError(path, "file", "does not exist");
  verify_table_file_checksum(path);  // before HDF5 parses anything
  const htri_t is = H5Fis_hdf5(path.c_str());
  if (is <= 0)
    throw FileFormatError(path, "file", "not an HDF5 file (a foreign or truncated file; expected a table "
                                        "written by munsat-tablegen generate)");
  const hid_t fid = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (fid < 0) throw FileFormatError(path, "file", "HDF5 cannot open it (truncated or corrupt)");
  file_id_ = fid;
  try {
    Reader rd{path_, fid};
    std::string format;
    if (!h5::read_string_attribute(fid, std::string(ts::kAttrFormat), format))
      rd.fail("/ attribute format", "missing: not a munsat capillary table (expected format = \"" +
                                        std::string(ts::kFormatName) + "\")");
    if (format != ts::kFormatName)
      rd.fail("/ attribute format", "is \"" + format + "\", expected \"" + std::string(ts::kFormatName) + "\"");
    int version = 0;
    if (!h5::read_int_attribute(fid, std::string(ts::kAttrSchemaVersion), version))
      rd.fail("/ attribute schema_version", "missing");
    if (version != ts::kSchemaVersion)
      rd.fail("/ attribute schema_version", fmt::format("is {}, this program reads version {} (regenerate the "
                                                        "table with this munsat-tablegen)", version, ts::kSchemaVersion));
    TableMetadata& m = header_.meta;
    m.file = path;
    if (!h5::read_string_attribute(fid, std::string(ts::kAttrContentDigest), m.content_digest))
      rd.fail("/ attribute content_digest", "missing (regenerate the table with this munsat-tablegen)");
    m.schema_version = version;
    h5::read_string_attribute(fid, std::string(ts::kAttrMaterial), m.material);
    h5::read_string_attribute(fid, std::string(ts::kAttrSpec), m.spec_toml);
    h5::read_string_attribute(fid, std::string(ts::kAttrGeneratorVersion), m.generator_version);
    h5::read_string_attribute(fid, std::string(ts::kAttrDerivatives), m.derivatives);
    h5::read_double_attribute(fid, std::string(ts::kAttrWorstResidual), m.worst_identity_residual);
    if (!h5::read_double_attribute(fid, std::string(ts::kAttrSurfaceTension), m.surface_tension) ||
        !(m.surface_tension > 0))
      rd.fail("/ attribute surface_tension_N_per_m", "missing or not > 0");
    h5::read_double_attribute(fid, std::string(ts::kAttrRelTolerance), m.rel_tol);

    header_.ustar = rd.read_axis(ts::kAxisUstar, ts::kUnitsUstar);
    header_.theta_deg = rd.read_axis(ts::kAxisTheta, ts::kUnitsTheta);
    header_.r = rd.read_axis(ts::kAxisRatio, ts::kUnitsRatio);
    header_.s = rd.read_axis(ts::kAxisS, ts::kUnitsS);
    if (header_.ustar.front() <= 0) rd.fail(std::string(ts::kAxisUstar), "values must be > 0");
    if (header_.theta_deg.front() < 0 || header_.theta_deg.back() >= 90)
      rd.fail(std::string(ts::kAxisTheta), "values must lie in [0, 90)");
    if (header_.r.front() < 1) rd.fail(std::string(ts::kAxisRatio), "values must be >= 1");
    const auto& s = header_.s;
    if (s.size() < 2 || s.front() != 0.0 || std::abs(s.back() - 1.0) > 1e-14)
      rd.fail(std::string(ts::kAxisS), "must run from 0 to 1 with at least 2 nodes");
    for (std::size_t j = 0; j < s.size(); ++j)
      if (std::abs(s[j] - double(j) / double(s.size() - 1)) > 1e-12)
        rd.fail(std::string(ts::kAxisS), fmt::format("not uniform: s[{}] = {}", j, s[j]));
    // Shapes and units of every dataset (cheap: metadata only).
    const std::vector<hsize_t> cshape{header_.n_u(), header_.n_t(), header_.n_r()};
    std::vector<hsize_t> bshape = cshape;
    bshape.push_back(header_.n_gap());
    auto check_meta = [&](std::string_view name, const std::vector<hsize_t>& shp, std::string_view units) {
      Handle d = rd.open_dataset(name);
      const auto dims = rd.shape(d.get(), name);
      if (dims != shp)
        rd.fail(std::string(name), "shape " + Reader::shape_text(dims) + ", expected " + Reader::shape_text(shp) +
                                       " (from the axes)");
      rd.check_units(d.get(), name, units);
    };
    check_meta(ts::kCurveRupture, cshape, ts::kUnitsCurveGap);
    check_meta(ts::kCurveMinGap, cshape, ts::kUnitsCurveGap);
    check_meta(ts::kCurveStatus, cshape, ts::kUnitsStatus);
    for (std::size_t q = 0; q < ts::kNumQuantities; ++q)
      check_meta("/bridge/" + std::string(ts::kBridgeQuantities[q]), bshape, ts::kUnits[q]);
    check_meta(ts::kBridgeValid, bshape, ts::kUnitsValid);
    if (H5Lexists(fid, std::string(ts::kCertificateGroup).c_str(), H5P_DEFAULT) > 0) read_certificate(&rd);
  } catch (...) {
    H5Fclose(fid);
    file_id_ = -1;
    throw;
  }
}

void TableFile::read_certificate(const void* reader) {
  namespace cf = certificate;
  const Reader& rd = *static_cast<const Reader*>(reader);
  TableCertificate& c = header_.cert;
  const std::string g(ts::kCertificateGroup);
  auto whole = [&](const std::string& name, const std::vector<hsize_t>& shp, std::vector<double>& out) {
    rd.read<double>(name, H5T_NATIVE_DOUBLE, H5T_FLOAT, "1", shp, std::vector<hsize_t>(shp.size(), 0), shp, out);
    rd.check_finite(name, out);
    for (std::size_t i = 0; i < out.size(); ++i)
      if (out[i] < 0) rd.fail(name, fmt::format("negative error {} at element {}", out[i], i));
  };
  const hsize_t na = cf::kNumAxes, nq = cf::kNumQuantities;
  std::vector<double> worst, rms, points;
  whole(g + "/worst", {na, nq}, worst);
  whole(g + "/rms", {na, nq}, rms);
  whole(g + "/points", {na}, points);
  for (std::size_t a = 0; a < na; ++a) {
    c.points[a] = points[a];
    for (std::size_t q = 0; q < nq; ++q) c.worst[a][q] = worst[a * nq + q], c.rms[a][q] = rms[a * nq + q];
  }
  const auto dims = ts::certificate_cell_dims(header_.n_u(), header_.n_t(), header_.n_r());
  c.grid_shape = {header_.n_u(), header_.n_t(), header_.n_r()};
  for (std::size_t a = 0; a < na; ++a)
    whole(g + "/cells_" + std::string(cf::kAxisNames[a]), std::vector<hsize_t>(dims[a].begin(), dims[a].end()), c.cells[a]);
  Handle grp(H5Gopen2(rd.fid, g.c_str(), H5P_DEFAULT));
  if (!grp.ok()) rd.fail(g, "cannot be opened as a group");
  h5::read_string_attribute(grp.get(), "scheme", c.scheme);
  h5::read_double_attribute(grp.get(), "tolerance", c.tolerance);
  std::string names;
  if (h5::read_string_attribute(grp.get(), "tolerance_quantities", names) && !names.empty()) {
    std::size_t pos = 0;
    while (pos <= names.size()) {
      const std::size_t e = std::min(names.find(',', pos), names.size());
      c.tolerance_quantities.push_back(names.substr(pos, e - pos));
      pos = e + 1;
    }
  }
  int converged = 1;
  h5::read_int_attribute(grp.get(), "converged", converged);
  c.converged = converged != 0;
  c.present = true;
}

TableFile::~TableFile() {
  if (file_id_ >= 0) H5Fclose(static_cast<hid_t>(file_id_));
}

TableData TableFile::read_block(std::size_t iu0, std::size_t nu, std::size_t it0, std::size_t nt, std::size_t ir0,
                                std::size_t nr) const {
  const TableData& h = header_;
  if (nu == 0 || nt == 0 || nr == 0 || iu0 + nu > h.n_u() || it0 + nt > h.n_t() || ir0 + nr > h.n_r())
    throw FileFormatError(path_, "read_block", "index box outside the table's axes");
  Reader rd{path_, static_cast<hid_t>(file_id_)};
  TableData b;
  b.meta = h.meta;
  if (iu0 == 0 && it0 == 0 && ir0 == 0 && nu == h.n_u() && nt == h.n_t() && nr == h.n_r()) b.cert = h.cert;
  b.ustar.assign(h.ustar.begin() + long(iu0), h.ustar.begin() + long(iu0 + nu));
  b.theta_deg.assign(h.theta_deg.begin() + long(it0), h.theta_deg.begin() + long(it0 + nt));
  b.r.assign(h.r.begin() + long(ir0), h.r.begin() + long(ir0 + nr));
  b.s = h.s;
  b.ustar_offset = iu0;
  b.theta_offset = it0;
  b.r_offset = ir0;
  const std::vector<hsize_t> cshape{h.n_u(), h.n_t(), h.n_r()}, cstart{iu0, it0, ir0}, ccount{nu, nt, nr};
  const std::vector<hsize_t> bshape{h.n_u(), h.n_t(), h.n_r(), h.n_gap()}, bstart{iu0, it0, ir0, 0},
      bcount{nu, nt, nr, h.n_gap()};
  rd.read<double>(ts::kCurveRupture, H5T_NATIVE_DOUBLE, H5T_FLOAT, ts::kUnitsCurveGap, cshape, cstart, ccount,
                  b.rupture_gap);
  rd.check_finite(ts::kCurveRupture, b.rupture_gap);
  rd.read<double>(ts::kCurveMinGap, H5T_NATIVE_DOUBLE, H5T_FLOAT, ts::kUnitsCurveGap, cshape, cstart, ccount,
                  b.min_gap);
  rd.check_finite(ts::kCurveMinGap, b.min_gap);
  rd.read<std::int32_t>(ts::kCurveStatus, H5T_NATIVE_INT32, H5T_INTEGER, ts::kUnitsStatus, cshape, cstart, ccount,
                        b.status);
  for (std::size_t q = 0; q < ts::kNumQuantities; ++q) {
    const std::string name = "/bridge/" + std::string(ts::kBridgeQuantities[q]);
    rd.read<double>(name, H5T_NATIVE_DOUBLE, H5T_FLOAT, ts::kUnits[q], bshape, bstart, bcount, b.bridge[q]);
    rd.check_finite(name, b.bridge[q]);
  }
  rd.read<std::uint8_t>(ts::kBridgeValid, H5T_NATIVE_UINT8, H5T_INTEGER, ts::kUnitsValid, bshape, bstart, bcount,
                        b.valid);
  for (std::size_t i = 0; i < b.valid.size(); ++i)
    if (b.valid[i] > 1) rd.fail(std::string(ts::kBridgeValid), fmt::format("value {} at element {} (0 or 1 allowed)", int(b.valid[i]), i));
  for (std::size_t c = 0; c < b.n_curves(); ++c) {
    if (b.status[c] < 0 || b.status[c] > 2)
      rd.fail(std::string(ts::kCurveStatus), fmt::format("value {} (0, 1 or 2 allowed)", b.status[c]));
    if (b.status[c] != int(ts::CurveStatus::kFailed) && !(b.rupture_gap[c] > b.min_gap[c] && b.min_gap[c] >= 0))
      rd.fail(std::string(ts::kCurveRupture), fmt::format("curve {}: rupture_gap {} not above min_gap {} >= 0", c,
                                                          b.rupture_gap[c], b.min_gap[c]));
  }
  return b;
}

TableData TableFile::read_all() const {
  return read_block(0, header_.n_u(), 0, header_.n_t(), 0, header_.n_r());
}

TableData read_table(const std::string& path) { return TableFile(path).read_all(); }

}  // namespace munsat
