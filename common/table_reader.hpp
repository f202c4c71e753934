#pragma once
// Reading a capillary table written by munsat-tablegen (schema: table_schema.hpp).
// Opening checks the format name, schema version, axes (present, 1-D, strictly increasing,
// in range, no NaN), the shape and "units" attribute of every dataset; read_block() reads a
// hyperslab (a u*, theta, r index box, all gaps) and checks it for NaN/Inf and a valid mask of
// 0/1. Any problem throws FileFormatError naming the file, the dataset and the problem
// (foreign or truncated HDF5 files included).
#include <cstddef>
#include <memory>
#include <string>

#include "common/table_data.hpp"

namespace munsat {

class TableFile {
 public:
  explicit TableFile(const std::string& path);
  ~TableFile();
  TableFile(const TableFile&) = delete;
  TableFile& operator=(const TableFile&) = delete;

  // Axes and metadata; the per-curve and per-bridge arrays are empty.
  const TableData& header() const { return header_; }
  const std::string& path() const { return path_; }
  // Index box [iu0, iu0+nu) x [it0, it0+nt) x [ir0, ir0+nr), every gap node.
  TableData read_block(std::size_t iu0, std::size_t nu, std::size_t it0, std::size_t nt, std::size_t ir0,
                       std::size_t nr) const;
  TableData read_all() const;

 private:
  void read_certificate(const void* reader);  // the optional /certificate group into header_.cert
  std::string path_;
  long long file_id_ = -1;  // hid_t
  TableData header_;
};

// The whole table (small tables, tools).
TableData read_table(const std::string& path);

}  // namespace munsat
