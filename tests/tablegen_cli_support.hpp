#pragma once
// Shared by the tests that run munsat-tablegen as a user does: the executable, a scratch folder
// per test program, spec files written there, and a small 4 x 4 x 4 x 9 table spec.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace munsat::testing {

inline const std::string kTablegenExe = std::string(MUNSAT_BINARY_DIR) + "/tablegen/munsat-tablegen";

// A scratch folder for `program` in this process (made when missing).
inline std::filesystem::path scratch_dir(const std::string& program) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("munsat_test_" + program + "_" + std::to_string(getpid()));
  std::filesystem::create_directories(d);
  return d;
}

// Writes `text` to `folder`/`name`; its path.
inline std::string write_spec(const std::filesystem::path& folder, const std::string& name, const std::string& text) {
  const std::string p = (folder / name).string();
  std::ofstream(p) << text;
  return p;
}

// theta 0-60 deg, u* 5-320, r 1-3.375 (4 nodes each), 9 gaps: 576 bridges, a second to generate.
inline std::string small_table_spec(const std::string& material_name) {
  return R"(
[material]
name = ")" + material_name + R"("
surface_tension = 0.073
theta_deg = [0.0, 20.0, 40.0, 60.0]
[grid]
ustar = [5.0, 20.0, 80.0, 320.0]
r = [1.0, 1.5, 2.25, 3.375]
n_gap = 9
)";
}

}  // namespace munsat::testing
