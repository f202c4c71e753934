#pragma once
// Time series in HDF5: one extendible 1-D float64 dataset per column under /timeseries (same
// names and units as the CSV columns; stage_type is omitted, the stage index is kept), appended
// and flushed row by row. h5py: f["timeseries/p_cont_Pa"][:].
#include <hdf5.h>

#include <string>
#include <vector>

namespace munsat::runtime {

class Hdf5Series {
 public:
  // append = true opens an existing file (a resumed run) and continues its datasets.
  Hdf5Series(const std::string& path, const std::vector<std::string>& columns, bool append);
  ~Hdf5Series();
  Hdf5Series(const Hdf5Series&) = delete;
  Hdf5Series& operator=(const Hdf5Series&) = delete;
  void append_row(const std::vector<double>& values);

 private:
  hid_t file_ = -1, group_ = -1;
  std::vector<hid_t> sets_;
  hsize_t rows_ = 0;
};

}  // namespace munsat::runtime
