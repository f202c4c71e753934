#pragma once
// Sub-boxes of the DEFAULT table's grid (tables/water_glass.toml, the same nodes): a lookup whose
// interpolation stencils (6 nodes per axis across theta, u*, r) lie inside a box is identical to
// the lookup in the full default table, at a fraction of its generation time. Shared by the
// lookup accuracy tests and the LAMMPS Eq. 4 = Eq. 5 test.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "common/table_lookup.hpp"
#include "tablegen/table_generator.hpp"
#include "tablegen/table_spec.hpp"
#include "tablegen/table_writer.hpp"

namespace default_grid {

inline munsat::tablegen::TableSpec default_spec() {
  return munsat::tablegen::load_table_spec(std::string(MUNSAT_SOURCE_DIR) + "/tables/water_glass.toml");
}

inline std::vector<double> sub(const std::vector<double>& v, std::size_t first, std::size_t count) {
  return {v.begin() + long(first), v.begin() + long(std::min(v.size(), first + count))};
}

// The default spec restricted to nu u* nodes from u0, nt theta nodes from t0, nr r nodes from r0.
inline munsat::tablegen::TableSpec box_spec(std::size_t u0, std::size_t nu, std::size_t t0, std::size_t nt,
                                            std::size_t r0, std::size_t nr) {
  munsat::tablegen::TableSpec s = default_spec();
  s.ustar = sub(s.ustar, u0, nu);
  s.theta_deg = sub(s.theta_deg, t0, nt);
  s.r = sub(s.r, r0, nr);
  return s;
}

inline munsat::TableData generate_box(std::size_t u0, std::size_t nu, std::size_t t0, std::size_t nt, std::size_t r0,
                                      std::size_t nr, std::size_t* invalid_points = nullptr) {
  munsat::tablegen::GenerateOptions opt;
  opt.progress = false;
  opt.certify = false;  // the certificate is tested in test_table_certificate
  opt.threads = 2;
  munsat::tablegen::GenerateSummary sum;
  munsat::TableData t = munsat::tablegen::generate_table(box_spec(u0, nu, t0, nt, r0, nr), opt, sum);
  if (invalid_points) *invalid_points = sum.invalid_points;
  return t;
}

// The box written once as an HDF5 table in the build tree's test cache (named by its nodes and a
// hash of the default spec's text), for programs that read a table file.
inline std::string box_table_file(std::size_t u0, std::size_t nu, std::size_t t0, std::size_t nt, std::size_t r0,
                                  std::size_t nr) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(MUNSAT_BINARY_DIR) / "test_cache";
  fs::create_directories(dir);
  std::ostringstream spec_text;
  spec_text << std::ifstream(std::string(MUNSAT_SOURCE_DIR) + "/tables/water_glass.toml").rdbuf();
  const std::string name = "default_box_" + std::to_string(std::hash<std::string>{}(spec_text.str())) + "_u" + std::to_string(u0) + "x" + std::to_string(nu) + "_t" + std::to_string(t0) +
                           "x" + std::to_string(nt) + "_r" + std::to_string(r0) + "x" + std::to_string(nr);
  const fs::path f = dir / (name + ".h5");
  if (!fs::exists(f)) {
    const munsat::TableData t = generate_box(u0, nu, t0, nt, r0, nr);
    const fs::path tmp = dir / (name + "_tmp_" + std::to_string(getpid()) + ".h5");
    munsat::tablegen::write_table(t, tmp.string());
    fs::rename(tmp, f);  // atomic: parallel test processes see a whole file or none
  }
  return f.string();
}

}  // namespace default_grid
