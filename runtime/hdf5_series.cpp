#include "runtime/hdf5_series.hpp"

#include <filesystem>
#include <stdexcept>

#include "common/input_error.hpp"

namespace munsat::runtime {

Hdf5Series::Hdf5Series(const std::string& path, const std::vector<std::string>& columns, bool append) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const bool reopen = append && std::filesystem::exists(path);
  file_ = reopen ? H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)
                 : H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw InputError("output.hdf5", path, "a writable HDF5 file");
  group_ = reopen ? H5Gopen2(file_, "timeseries", H5P_DEFAULT)
                  : H5Gcreate2(file_, "timeseries", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (group_ < 0) throw FileFormatError(path, "/timeseries", "missing group");
  for (const auto& c : columns) {
    hid_t ds = -1;
    if (reopen) {
      ds = H5Dopen2(group_, c.c_str(), H5P_DEFAULT);
      if (ds < 0) throw FileFormatError(path, "/timeseries/" + c, "missing dataset");
      hid_t sp = H5Dget_space(ds);
      hsize_t n = 0;
      H5Sget_simple_extent_dims(sp, &n, nullptr);
      H5Sclose(sp);
      rows_ = n;
    } else {
      hsize_t dims = 0, maxd = H5S_UNLIMITED, chunk = 256;
      hid_t sp = H5Screate_simple(1, &dims, &maxd);
      hid_t pl = H5Pcreate(H5P_DATASET_CREATE);
      H5Pset_chunk(pl, 1, &chunk);
      ds = H5Dcreate2(group_, c.c_str(), H5T_IEEE_F64LE, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
      H5Pclose(pl);
      H5Sclose(sp);
      if (ds < 0) throw FileFormatError(path, "/timeseries/" + c, "cannot create dataset");
    }
    sets_.push_back(ds);
  }
}

Hdf5Series::~Hdf5Series() {
  for (hid_t d : sets_) H5Dclose(d);
  if (group_ >= 0) H5Gclose(group_);
  if (file_ >= 0) H5Fclose(file_);
}

void Hdf5Series::append_row(const std::vector<double>& values) {
  const hsize_t n = rows_ + 1, one = 1, off = rows_;
  for (std::size_t c = 0; c < sets_.size() && c < values.size(); ++c) {
    H5Dset_extent(sets_[c], &n);
    hid_t fs = H5Dget_space(sets_[c]);
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, &off, nullptr, &one, nullptr);
    hid_t ms = H5Screate_simple(1, &one, nullptr);
    H5Dwrite(sets_[c], H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &values[c]);
    H5Sclose(ms);
    H5Sclose(fs);
  }
  rows_ = n;
  H5Fflush(file_, H5F_SCOPE_LOCAL);
}

}  // namespace munsat::runtime
