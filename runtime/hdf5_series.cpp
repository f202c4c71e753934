#include "runtime/hdf5_series.hpp"

#include <hdf5.h>

#include <filesystem>
#include <span>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/table_hdf5.hpp"

namespace munsat::runtime {

using h5::Handle;

namespace {

constexpr const char* kGroup = "timeseries";

[[noreturn]] void build_failed(const std::string& path, const std::string& what) {
  throw std::runtime_error("building " + path + " in memory: " + what);
}

}  // namespace

Hdf5Series::Hdf5Series(const std::string& path, const std::vector<std::string>& columns, bool append)
    : path_(path), columns_(columns), data_(columns.size()) {
  h5::silence_errors();
  if (!append || !std::filesystem::exists(path)) {
    write();  // an empty series: the file exists from the start
    return;
  }
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!f.ok()) throw FileFormatError(path, "file", "not a readable HDF5 time series (output.hdf5)");
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::string name = std::string("/") + kGroup + "/" + columns[c];
    if (H5Lexists(f.get(), (std::string("/") + kGroup).c_str(), H5P_DEFAULT) <= 0 ||
        H5Lexists(f.get(), name.c_str(), H5P_DEFAULT) <= 0)
      throw FileFormatError(path, name, "missing dataset");
    Handle d(H5Dopen2(f.get(), name.c_str(), H5P_DEFAULT));
    Handle sp(H5Dget_space(d.get()));
    hsize_t n = 0;
    if (!d.ok() || H5Sget_simple_extent_ndims(sp.get()) != 1 || H5Sget_simple_extent_dims(sp.get(), &n, nullptr) < 0)
      throw FileFormatError(path, name, "not a 1-D dataset");
    if (c > 0 && n != rows_) throw FileFormatError(path, name, "length differs from the other columns");
    rows_ = n;
    data_[c].resize(n);
    if (n > 0 && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data_[c].data()) < 0)
      throw FileFormatError(path, name, "unreadable");
  }
}

void Hdf5Series::truncate_to(std::size_t n) {
  if (n > rows_)
    throw FileFormatError(path_, "/timeseries", "has " + std::to_string(rows_) + " rows, the checkpoint records " +
                                                    std::to_string(n));
  for (auto& col : data_) col.resize(n);
  rows_ = n;
  write();
}

void Hdf5Series::append_row(const std::vector<double>& values) {
  for (std::size_t c = 0; c < data_.size(); ++c) data_[c].push_back(c < values.size() ? values[c] : 0.0);
  ++rows_;
  write();
}

void Hdf5Series::write() const {
  std::vector<unsigned char> image;
  {
    Handle f = h5::create_memory_file(path_);
    Handle g(H5Gcreate2(f.get(), kGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    if (!g.ok()) build_failed(path_, "cannot create /timeseries");
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    if (!dcpl.ok() || H5Pset_obj_track_times(dcpl.get(), 0) < 0) build_failed(path_, "dataset properties");
    const hsize_t n = rows_;
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      Handle sp(H5Screate_simple(1, &n, nullptr));
      Handle d(H5Dcreate2(g.get(), columns_[c].c_str(), H5T_IEEE_F64LE, sp.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
      if (!d.ok()) build_failed(path_, "cannot create /timeseries/" + columns_[c]);
      if (n > 0 && H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data_[c].data()) < 0)
        build_failed(path_, "cannot write /timeseries/" + columns_[c]);
    }
    image = h5::memory_file_image(f.get(), path_);
  }
  write_file_atomically(path_, image);
}

}  // namespace munsat::runtime
