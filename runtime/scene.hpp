#pragma once
// Scene description (TOML, SI units). Every key, its default and its allowed range are listed in
// runtime/README.md; parse_scene() rejects unknown keys, wrong types and out-of-range values with
// an InputError naming the key (e.g. "stage.2.R"), the value and what is allowed.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "runtime/stage_type.hpp"
#include "runtime/contact/choice.hpp"

namespace munsat::runtime {

struct StageSpec {
  StageType type = StageType::generate;
  std::string key;     // "stage.N", N = file_index
  int file_index = 0;  // index in the scene file's [[stage]] array (skipped stages keep their numbers)
  std::int64_t max_steps = 10'000'000;
  double damping = std::numeric_limits<double>::quiet_NaN();  // Cundall damping of this stage; NaN: integrator.damping
  // generate
  double porosity = 0.75;
  std::int64_t seed = 1;
  std::string method = "insert";  // "insert" (random sequential insertion) or "quench" (runtime/packing.hpp)
  // compact / stabilize / triaxial (servo)
  double p = 20e3;                                              // target mean stress (Pa)
  double friction_deg = std::numeric_limits<double>::quiet_NaN();  // NaN: material's
  double unbalanced_tol = 0.01;
  double stress_tol = 0.01;
  double max_rate = 100.0;  // max |strain rate| of the servo (1/s)
  double gain = 0.05;       // fraction of the stress error corrected per step
  // strain_path / triaxial
  double R = 1.0;
  double rate = 10.0;       // d eps1/dt (1/s), compression positive
  double target = 0.05;     // strain_path: ||eps|| (Eq. 7) at which the stage ends
  double lateral_stress = std::numeric_limits<double>::quiet_NaN();  // triaxial (Pa); NaN: current
  double target_eps1 = 0.1;  // triaxial: eps1 at which the stage ends
  bool p_given = false;
  // wet: impose the capillary pressure u_c (Pa) with bridges at every contact, then
  // re-equilibrate at the total mean stress p (servo on Sigma = sigma_cont + sigma_cap)
  double u_c = 0.0;
  bool form_distant = false;  // also form bridges at every pair closer than its rupture distance
};

struct Scene {
  // [material]
  double density = 2650.0;
  double young = 1e8;
  double stiffness_ratio = 0.25;  // tangential law "linear" (also in contact.values)
  double friction_deg = 30.0;
  ContactChoice contact;           // material.normal / tangential / rolling and the keys those laws read
  double surface_tension = 0.073;  // N/m (capillary bridges, wet stages only)
  double contact_angle = 0.0;      // deg
  std::string table;               // capillary table (munsat-tablegen generate); "" or "auto": made for the
                                   // scene and cached (runtime/scene_table.hpp); loaded only by wet scenes
  double table_tolerance = 1e-5;   // certified F* error of an "auto" table
  bool wet() const { for (const auto& s : stages) if (s.type == StageType::wet) return true; return false; }
  // [particles]
  std::int64_t count = 1000;
  double radius_min = 11.875e-6;
  double radius_max = 13.125e-6;
  std::vector<std::array<double, 4>> positions;  // explicit [x, y, z, r]
  bool allow_overlap = false;
  std::string file;                              // packing file (from --export-packing)
  std::array<double, 9> cell_matrix{};           // H from the packing file (row-major), else zero
  // [cell]
  std::array<double, 3> cell_size{0.0, 0.0, 0.0};
  // [integrator]
  double damping = 0.2;
  double dt_fraction = 0.5;
  double dt = 0.0;
  double skin_factor = 0.2;
  double interaction_gap = 0.0;
  std::int64_t threads = 0;
  // [output]
  std::string out_dir = ".";
  std::string csv = "timeseries.csv";
  std::string hdf5;  // "" = none
  std::int64_t every = 1000;
  std::int64_t vtk_every = 0;
  bool orientations = false;  // integrate orientations and write them to the VTK frames
  std::string checkpoint = "checkpoint.bin";
  std::int64_t checkpoint_every = 0;
  double progress_interval = 1.0;
  // coordination_near: pairs closer than (1 + near_range)(R_i + R_j) (-); NaN: not counted (the
  // column is NaN), as the search costs about a list build per output row
  double near_range = std::numeric_limits<double>::quiet_NaN();
  // [[stage]]
  std::vector<StageSpec> stages;
  // the TOML text after overrides (stored in checkpoints)
  std::string text;
};

// The embedded default scene (a small dense packing sheared along R = 1).
const std::string& default_scene_text();

// Parses TOML text, applies --set overrides ("a.b.c=value", stage index 0-based), validates.
Scene parse_scene(const std::string& text, const std::string& source,
                  const std::vector<std::string>& overrides);
Scene load_scene_file(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace munsat::runtime
