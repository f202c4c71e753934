#pragma once
// Writes a TableData to an HDF5 file following common/table_schema.hpp. The file is written as
// PATH.tmp and renamed to PATH at the end, so an interrupted run never leaves a file that looks
// complete.
#include <string>

#include "common/table_data.hpp"

namespace munsat::tablegen {

// Throws InputError("--out", path, ...) when PATH (or PATH.tmp) cannot be written. Call it before
// a long generation.
void check_output_writable(const std::string& path);

void write_table(const TableData& t, const std::string& path);

}  // namespace munsat::tablegen
