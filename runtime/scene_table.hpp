#pragma once
// A capillary table made for one wet scene (material.table omitted or "auto"): exactly the slice
// it needs (its contact angle, the u* = u_c R2/gamma its radii and every wet stage's u_c give,
// r = R2/R1 from 1 to its radius ratio, every gap up to rupture), built by munsat-tablegen's
// adaptive generator to material.table_tolerance on F* (certified, tables/README.md) and kept
// in a cache folder under a name that is a content hash of its spec (and of the generator
// version), so a second run with the same scene reuses it and a changed theta, u_c, radius range
// or tolerance builds another. A cached file is opened and checked (format, checksums, the spec
// it was made from, its certificate) before it is used; one that fails is rebuilt, never trusted.
//
// Cache folder: $MUNSAT_TABLE_CACHE, else $XDG_CACHE_HOME/munsat/tables, else
// $HOME/.cache/munsat/tables.
#include <string>
#include <vector>

namespace munsat {

struct SceneTableRequest {
  double surface_tension = 0.073;  // N/m
  double contact_angle_deg = 0.0;
  double radius_min = 0.0, radius_max = 0.0;  // m
  std::vector<double> u_c;                    // Pa, every wet stage's
  double tolerance = 1e-5;                    // certified F* error
};

struct SceneTable {
  std::string path;
  bool built = false;     // false: reused from the cache
  std::string rebuilt_because;  // non-empty when a cached file was refused
  double seconds = 0.0;   // build time (0 when reused)
};

// The TOML spec of the scene's table (deterministic text: the cache key hashes it).
std::string scene_table_spec(const SceneTableRequest& req);
std::string default_table_cache();
// Builds or reuses the table; prints where it is, its size, its certified error and the time.
SceneTable scene_table(const SceneTableRequest& req, const std::string& cache_dir);

}  // namespace munsat
