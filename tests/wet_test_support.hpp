#pragma once
// Shared by tests/test_wet_*.cpp: a small capillary table (generated once, cached in the build
// directory, named by the file format version and the spec; never the full default table) and helpers.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "tablegen/table_generator.hpp"
#include "tablegen/table_spec.hpp"
#include "tablegen/table_writer.hpp"

namespace wet_test {

// theta 0-50 deg, u* 2.5-160 (doubling: 20 and 40 are nodes), r 1-1.5. The test scenes use
// gamma = 0.073 N/m, theta = 0, radii 12.5 um +- 5 % (r <= 1.105) and u_c = 116800 Pa
// (u* = 20 at 12.5 um), and u_c up to 3 times that (u* <= 62).
inline const std::string kSpec = R"(
[material]
name = "wet test water"
surface_tension = 0.073
theta_deg = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0]
[grid]
ustar = { min = 2.5, max = 160.0, count = 7 }
r = { min = 1.0, max = 1.5, count = 6 }
n_gap = 13
)";

inline constexpr double kGamma = 0.073;
inline constexpr double kUc = 116800.0;  // u* = 20 at R = 12.5 um

inline const std::string& table_path() {
  static const std::string p = [] {
    namespace fs = std::filesystem;
    const fs::path dir = fs::path(MUNSAT_BINARY_DIR) / "test_cache";
    fs::create_directories(dir);
    const fs::path f = dir / ("wet_small_v2_" + std::to_string(std::hash<std::string>{}(kSpec)) + ".h5");
    if (!fs::exists(f)) {
      munsat::tablegen::GenerateOptions opt;
      opt.progress = false;
      opt.certify = false;  // the certificate is tested in test_table_certificate
      munsat::tablegen::GenerateSummary sum;
      const auto t = munsat::tablegen::generate_table(munsat::tablegen::parse_table_spec(kSpec, "wet test"), opt, sum);
      const fs::path tmp = dir / ("wet_small_tmp_" + std::to_string(getpid()) + ".h5");
      munsat::tablegen::write_table(t, tmp.string());
      fs::rename(tmp, f);  // atomic: parallel test processes see a whole file or none
    }
    return f.string();
  }();
  return p;
}

// A random packing of 60 spheres compacted to 20 kPa, then a wet stage at u_c = kUc (bridges at
// every contact, and at a distance with `distant`), then extra_stages; no output files.
inline std::string packing_scene(const std::string& extra_stages = "", bool distant = true,
                                 std::int64_t wet_steps = 20000) {
  return R"([material]
friction_deg = 30.0
surface_tension = 0.073
contact_angle = 0.0
table = ")" + table_path() + R"("
[particles]
count = 60
[output]
csv = ""
checkpoint = ""
progress_interval = 0
[[stage]]
type = "generate"
porosity = 0.7
seed = 3
[[stage]]
type = "compact"
p = 20.0e3
friction_deg = 0.0
[[stage]]
type = "wet"
u_c = 116800.0
p = 20.0e3
form_distant = )" + std::string(distant ? "true" : "false") + R"(
max_steps = )" + std::to_string(wet_steps) + "\n" + extra_stages;
}

}  // namespace wet_test
