#pragma once
// The one list of output columns. It produces the CSV header and rows, the HDF5 /timeseries
// datasets and the column table of runtime/README.md (a test checks that the table there is
// column_table_markdown()). A column added here appears in all three.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "runtime/measure.hpp"

namespace munsat::runtime {

struct OutputColumn {
  enum class Format {
    integer,  // CSV: the integer ({}); HDF5: float64
    real,     // CSV: {:.10g}
    real12,   // CSV: {:.12g} (the capillary columns)
    text      // CSV only (stage_type): not an HDF5 dataset
  };
  std::string name;     // CSV header, HDF5 dataset /timeseries/<name>
  std::string unit;     // SI unit, or the scaling of a dimensionless quantity
  std::string meaning;  // documentation (one line)
  Format format = Format::real;
  bool wet = false;     // written in wet scenes only (after the dry columns)
  std::function<double(const Measure&)> value;  // unused for text columns
  std::string family;   // documentation: consecutive columns of one family share a table row
  bool in_hdf5() const { return format != Format::text; }
};

// Every column, the dry ones first, in output order.
const std::vector<OutputColumn>& output_columns();
// The columns a scene writes (wet: dry + capillary).
std::vector<const OutputColumn*> scene_columns(bool wet);

std::string csv_header(bool wet);              // no trailing newline
std::string csv_row(const Measure& m);         // no trailing newline; m.wet selects the columns
std::vector<std::string> hdf5_columns(bool wet);
std::vector<double> hdf5_row(const Measure& m);

// The Markdown table of runtime/README.md's "Output columns" section.
std::string column_table_markdown();

}  // namespace munsat::runtime
