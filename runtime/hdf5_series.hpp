#pragma once
// Time series in HDF5: one 1-D float64 dataset per column under /timeseries (same names and units
// as the CSV columns; stage_type is omitted, the stage index is kept). h5py:
// f["timeseries/p_cont_Pa"][:].
//
// The rows are kept in memory and the whole file is rewritten at every row: built in memory (HDF5
// core driver, no timestamps, contiguous datasets), so its bytes are a function of the rows alone,
// then written to FILE.tmp with checked writes and renamed. The file on disk is therefore always a
// complete series (a run killed at any moment leaves the rows written so far), a resumed run that
// keeps the checkpoint's rows writes the same bytes as an uninterrupted one, and a full disk is an
// IoError naming the file (nothing left open in HDF5). The series is small (a row per output step),
// so the rewrite costs little beside the steps between two rows.
#include <cstddef>
#include <string>
#include <vector>

namespace munsat::runtime {

class Hdf5Series {
 public:
  // append = true reads the rows of an existing file (a resumed run; FileFormatError when it is
  // not a series with these columns) and continues after them.
  Hdf5Series(const std::string& path, const std::vector<std::string>& columns, bool append);
  Hdf5Series(const Hdf5Series&) = delete;
  Hdf5Series& operator=(const Hdf5Series&) = delete;
  void append_row(const std::vector<double>& values);  // IoError when the file cannot be written
  std::size_t rows() const { return rows_; }
  // Keeps the first n rows (a resume from a checkpoint taken at n rows) and rewrites the file.
  // FileFormatError when fewer than n rows are present.
  void truncate_to(std::size_t n);

 private:
  void write() const;
  std::string path_;
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> data_;  // per column
  std::size_t rows_ = 0;
};

}  // namespace munsat::runtime
