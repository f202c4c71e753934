#include "runtime/scene_table.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "common/table_reader.hpp"
#include "tablegen/table_generator.hpp"
#include "tablegen/table_spec.hpp"
#include "tablegen/table_writer.hpp"

namespace munsat {

namespace fs = std::filesystem;

std::string scene_table_spec(const SceneTableRequest& q) {
  if (q.u_c.empty()) throw InputError("stage.u_c", "(none)", "a wet stage with u_c > 0");
  const double uc_lo = *std::min_element(q.u_c.begin(), q.u_c.end()), uc_hi = *std::max_element(q.u_c.begin(), q.u_c.end());
  // The u* and r ranges as SceneLookup computes them (u_c R / gamma, R_max / R_min), so that
  // every slice the scene asks for lies on the table's axes exactly.
  const double u_lo = uc_lo * q.radius_min / q.surface_tension, u_hi = uc_hi * q.radius_max / q.surface_tension;
  const double r_hi = q.radius_max / q.radius_min;
  auto axis = [](double lo, double hi) {
    return hi > lo ? fmt::format("[{:.17g}, {:.17g}]", lo, hi) : fmt::format("[{:.17g}]", lo);
  };
  return fmt::format(
      "# made by munsat-run for a wet scene (material.table = \"auto\"); the axes are the start of an\n"
      "# adaptive grid over the scene's domain\n"
      "[material]\nname = \"scene table\"\nsurface_tension = {:.17g}\ntheta_deg = [{:.17g}]\n"
      "[grid]\nustar = {}\nr = {}\nn_gap = 9\n"
      "[solver]\nrel_tol = 1e-10\n"
      "[adapt]\ntolerance = {:.17g}\nquantities = [\"force\"]\n",
      q.surface_tension, q.contact_angle_deg, axis(u_lo, u_hi), axis(1.0, r_hi), q.tolerance);
}

std::string default_table_cache() {
  if (const char* d = std::getenv("MUNSAT_TABLE_CACHE"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return (fs::path(x) / "munsat" / "tables").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".cache" / "munsat" / "tables").string();
  return (fs::temp_directory_path() / "munsat-tables").string();
}

namespace {

// FNV-1a, 64 bit: the cache key (not a security measure; a file found under it is checked).
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

// Empty when the cached file is usable, else why not.
std::string refuse(const std::string& path, const std::string& spec) {
  try {
    TableFile f(path);
    if (f.header().meta.spec_toml != spec) return "it was made from another spec";
    if (!f.header().cert.present) return "it has no certificate";
    (void)f.read_all();  // every dataset readable and finite
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace

SceneTable scene_table(const SceneTableRequest& q, const std::string& cache_dir) {
  tablegen::check_tolerance(q.tolerance, "material.table_tolerance");
  const std::string spec = scene_table_spec(q);
  const std::string key = spec + "\ngenerator " + MUNSAT_VERSION + ", schema " + std::to_string(table_schema::kSchemaVersion);
  const std::string dir = cache_dir.empty() ? default_table_cache() : cache_dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec))
    throw InputError("MUNSAT_TABLE_CACHE", dir, "a folder munsat-run can create and write (the scene's table cache)");
  SceneTable out;
  out.path = (fs::path(dir) / fmt::format("scene_{:016x}.h5", fnv1a(key))).string();
  if (fs::exists(out.path, ec)) {
    out.rebuilt_because = refuse(out.path, spec);
    if (out.rebuilt_because.empty()) {
      const TableData h = TableFile(out.path).header();
      fmt::print("material.table = auto: reusing {} ({:.1f} KB, u* {} x theta {} x r {} x gap {}); certified {}\n",
                 out.path, double(fs::file_size(out.path, ec)) / 1024.0, h.n_u(), h.n_t(), h.n_r(), h.n_gap(),
                 certificate_text(h.cert.bound()));
      return out;
    }
    fmt::print("material.table = auto: the cached {} is not usable ({}); building it again\n", out.path,
               out.rebuilt_because);
  }
  const auto t0 = std::chrono::steady_clock::now();
  tablegen::GenerateOptions opt;
  opt.progress = false;
  tablegen::GenerateSummary sum;
  const TableData t = tablegen::generate_table(tablegen::parse_table_spec(spec, "scene table"), opt, sum);
  if (sum.problem_curves > 0)
    throw std::runtime_error("the scene's capillary table could not be built: " +
                             (sum.problems.empty() ? std::string("curves failed") : sum.problems.front()));
  tablegen::write_table(t, out.path);
  out.built = true;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("material.table = auto: built {} in {:.2f} s ({:.1f} KB, u* {} x theta {} x r {} x gap {}, {} rounds); "
             "certified {}\n",
             out.path, out.seconds, double(fs::file_size(out.path, ec)) / 1024.0, t.n_u(), t.n_t(), t.n_r(), t.n_gap(),
             sum.rounds, certificate_text(t.cert.bound()));
  return out;
}

}  // namespace munsat
