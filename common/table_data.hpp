#pragma once
// A capillary table (or a rectangular block of one) in memory, laid out as in the HDF5 file
// (table_schema.hpp): per-bridge arrays [n_u, n_t, n_r, n_gap], per-curve arrays [n_u, n_t, n_r].
// Written by munsat-tablegen (tablegen/table_writer.hpp), read by common/table_reader.hpp.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/table_certificate.hpp"
#include "common/table_schema.hpp"

namespace munsat {

struct TableMetadata {
  std::string file;               // where it was read from (empty when generated in memory)
  std::string material;
  double surface_tension = 0.0;   // N/m
  double rel_tol = 0.0;           // solver relative tolerance
  std::string spec_toml;
  std::string generator_version;
  int schema_version = table_schema::kSchemaVersion;
  double worst_identity_residual = 0.0;
  std::string derivatives;        // how dforce_ds / dvolume_ds were obtained
  std::string content_digest;     // "crc32:xxxxxxxx" (common/table_digest.hpp); set when read from a file
};

struct TableData {
  TableMetadata meta;
  std::vector<double> ustar, theta_deg, r, s;  // axes of this block
  // Offsets of this block in the file's full axes (0 for a whole table).
  std::size_t ustar_offset = 0, theta_offset = 0, r_offset = 0;
  std::vector<double> rupture_gap, min_gap;    // [n_u, n_t, n_r]
  std::vector<std::int32_t> status;            // [n_u, n_t, n_r] (table_schema::CurveStatus)
  std::array<std::vector<double>, table_schema::kNumQuantities> bridge;  // [n_u, n_t, n_r, n_gap]
  std::vector<std::uint8_t> valid;             // [n_u, n_t, n_r, n_gap]
  TableCertificate cert;                       // of the whole table (not of a block)

  std::size_t n_u() const { return ustar.size(); }
  std::size_t n_t() const { return theta_deg.size(); }
  std::size_t n_r() const { return r.size(); }
  std::size_t n_gap() const { return s.size(); }
  std::size_t n_curves() const { return n_u() * n_t() * n_r(); }
  std::size_t curve_index(std::size_t iu, std::size_t it, std::size_t ir) const {
    return (iu * n_t() + it) * n_r() + ir;
  }
  std::size_t point_index(std::size_t iu, std::size_t it, std::size_t ir, std::size_t j) const {
    return curve_index(iu, it, ir) * n_gap() + j;
  }
  // Allocates every array (zero-filled) for the current axes.
  void allocate() {
    const std::size_t nc = n_curves(), np = nc * n_gap();
    rupture_gap.assign(nc, 0.0);
    min_gap.assign(nc, 0.0);
    status.assign(nc, 0);
    for (auto& q : bridge) q.assign(np, 0.0);
    valid.assign(np, 0);
  }
};

}  // namespace munsat
