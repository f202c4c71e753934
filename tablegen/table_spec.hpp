#pragma once
// The TOML spec of a capillary table (tables/*.toml, documented in tables/README.md):
//
//   [material]
//   name = "water on glass"
//   surface_tension = 0.073                              # gamma, N/m, > 0
//   theta_deg = { min = 0.0, max = 60.0, count = 13 }    # or a list; each in [0, 90)
//   [grid]
//   ustar = { min = 1.0, max = 5000.0, count = 40 }      # or a list; each > 0
//   # instead of ustar: ustar_from = { capillary_pressure_pa = [pmin, pmax],
//   #                                  particle_radius_m = [Rmin, Rmax], count = N }
//   r = { min = 1.0, max = 10.0, count = 16 }            # or a list; each >= 1
//   n_gap = 33                                           # gap nodes per curve, >= 5
//   [solver]
//   rel_tol = 1e-10
//   [adapt]                                              # optional: adaptive grid
//   tolerance = 1e-4                                     # certified error to reach, in [1e-9, 0.1]
//   quantities = ["force", "volume"]                     # optional (default: every certified one)
//   max_curves = 200000                                  # optional cap on the table's curves
//
// A range is { min, max, count [, spacing = "linear" | "geometric"] }; the default spacing is
// linear for theta_deg, geometric for ustar and r. Every key is validated; any problem throws
// munsat::InputError naming the key (dotted path), the value and what is allowed.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace munsat::tablegen {

struct TableSpec {
  std::string material;
  double surface_tension = 0.0;       // N/m
  std::vector<double> theta_deg;      // strictly increasing, in [0, 90)
  std::vector<double> ustar;          // strictly increasing, > 0
  std::vector<double> r;              // strictly increasing, >= 1
  int n_gap = 0;                      // >= 5
  double rel_tol = 1e-10;             // solver relative tolerance
  double tolerance = 0.0;             // adapt.tolerance (0: fixed grid)
  std::vector<std::string> tolerance_quantities;  // adapt.quantities (empty: all certified ones)
  std::size_t max_curves = 200000;    // adapt.max_curves
  std::string text;                   // the spec, verbatim (stored in the table)
  std::string source;                 // file name, for messages
};

TableSpec parse_table_spec(std::string_view toml_text, const std::string& source = "spec");
TableSpec load_table_spec(const std::string& path);  // InputError if unreadable
// InputError naming `key` unless tol is in [1e-9, 0.1].
void check_tolerance(double tol, const std::string& key);

}  // namespace munsat::tablegen
