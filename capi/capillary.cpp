// The C interface of munsat/capillary.h over common/table_lookup.hpp (SceneLookup, PairBridge).
// Every entry point catches every exception and turns it into a status and a thread-local message.
#include "munsat/capillary.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <new>
#include <string>
#include <type_traits>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "common/table_lookup.hpp"

struct munsat_table {
  munsat::SceneLookup lookup;
  double max_rupture_m = 0.0;
};

struct munsat_bridge {
  munsat::PairBridge bridge;
  double surface_tension;  // N/m, of the scene it was made for
};

namespace {

thread_local std::string last_error;

munsat_status fail(munsat_status s, std::string message) {
  last_error = std::move(message);
  return s;
}

// Runs f, mapping every exception to a status (the only place exceptions are caught).
template <class F>
munsat_status guarded(F&& f) {
  try {
    f();
    last_error.clear();
    return MUNSAT_OK;
  } catch (const munsat::InputError& e) {
    const std::string& k = e.key();
    const bool range = k.rfind("ustar", 0) == 0 || k.rfind("r range", 0) == 0 || k == "theta_deg" || k == "r";
    return fail(range ? MUNSAT_ERROR_RANGE : MUNSAT_ERROR_ARGUMENT, e.what());
  } catch (const munsat::FileFormatError& e) {
    return fail(MUNSAT_ERROR_FILE, e.what());
  } catch (const std::bad_alloc&) {
    return fail(MUNSAT_ERROR_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    // HDF5 and I/O failures of an unreadable file arrive as runtime_error from the reader
    return fail(MUNSAT_ERROR_FILE, e.what());
  } catch (...) {
    return fail(MUNSAT_ERROR_INTERNAL, "unknown internal error");
  }
}

munsat_status null_argument(const char* name) {
  return fail(MUNSAT_ERROR_ARGUMENT, fmt::format("invalid {} = NULL: a valid pointer is required", name));
}

munsat_status check_gap(double gap) {
  if (std::isfinite(gap)) return MUNSAT_OK;
  return fail(MUNSAT_ERROR_ARGUMENT, fmt::format("invalid gap = {}: a finite distance (m)", gap));
}

// The scene's largest rupture distance (m): d_rupt of the pair curves on a 9 x 9 grid of the
// radius range (R2 in [radius_min, radius_max], R1 in [radius_min, R2]), plus 1 % for the
// variation between grid points (d_rupt varies smoothly with R1 and R2 at fixed u_c; the corners
// of the range are grid points). The curves are made once and stay in the lookup's cache.
double max_rupture_m(const munsat::SceneLookup& lookup) {
  const double lo = lookup.scene().radius_min, hi = lookup.scene().radius_max;
  constexpr int kGrid = 9;
  double dmax = 0.0;
  for (int a = 0; a < kGrid; ++a) {
    const double r2 = lo + (hi - lo) * a / (kGrid - 1);
    for (int b = 0; b < kGrid; ++b) {
      const double r1 = lo + (r2 - lo) * b / (kGrid - 1);
      dmax = std::max(dmax, lookup.pair(r1, r2).rupture_gap_m());
    }
  }
  return 1.01 * dmax;
}

}  // namespace

extern "C" {

int munsat_api_version(void) { return MUNSAT_CAPILLARY_API_VERSION; }
const char* munsat_version(void) { return MUNSAT_VERSION; }
const char* munsat_last_error(void) { return last_error.c_str(); }

const char* munsat_status_name(munsat_status s) {
  switch (s) {
    case MUNSAT_OK: return "ok";
    case MUNSAT_ERROR_ARGUMENT: return "invalid argument";
    case MUNSAT_ERROR_FILE: return "table file error";
    case MUNSAT_ERROR_RANGE: return "outside the table";
    case MUNSAT_ERROR_MEMORY: return "out of memory";
    case MUNSAT_ERROR_INTERNAL: return "internal error";
  }
  return "unknown status";
}

munsat_status munsat_table_open(const char* path, const munsat_scene* scene, munsat_table** table) {
  if (table == nullptr) return null_argument("table");
  *table = nullptr;
  if (path == nullptr) return null_argument("path");
  if (scene == nullptr) return null_argument("scene");
  if (scene->method != MUNSAT_CUBIC && scene->method != MUNSAT_LINEAR)
    return fail(MUNSAT_ERROR_ARGUMENT,
                fmt::format("invalid scene.method = {}: MUNSAT_CUBIC (0) or MUNSAT_LINEAR (1)", int(scene->method)));
  return guarded([&] {
    munsat::SceneLookup::Scene s;
    s.surface_tension = scene->surface_tension;
    s.theta_deg = scene->contact_angle_deg;
    s.capillary_pressure = scene->capillary_pressure;
    s.radius_min = scene->radius_min;
    s.radius_max = scene->radius_max;
    s.method = scene->method == MUNSAT_LINEAR ? munsat::interp::Method::kLinear : munsat::interp::Method::kCubic;
    if (!std::isfinite(s.capillary_pressure))
      throw munsat::InputError("capillary_pressure", fmt::format("{}", s.capillary_pressure), "> 0 (Pa), finite");
    auto* t = new munsat_table{munsat::SceneLookup(path, s), 0.0};
    t->max_rupture_m = max_rupture_m(t->lookup);
    *table = t;
  });
}

munsat_status munsat_table_set_capillary_pressure(munsat_table* table, double capillary_pressure) {
  if (table == nullptr) return null_argument("table");
  return guarded([&] {
    if (!std::isfinite(capillary_pressure))
      throw munsat::InputError("capillary_pressure", fmt::format("{}", capillary_pressure), "> 0 (Pa), finite");
    table->lookup.set_capillary_pressure(capillary_pressure);
    table->max_rupture_m = max_rupture_m(table->lookup);
  });
}

munsat_status munsat_table_max_rupture_distance(const munsat_table* table, double* distance) {
  if (table == nullptr) return null_argument("table");
  if (distance == nullptr) return null_argument("distance");
  *distance = table->max_rupture_m;
  return MUNSAT_OK;
}

void munsat_table_close(munsat_table* table) { delete table; }

munsat_status munsat_bridge_open(const munsat_table* table, double radius_a, double radius_b, munsat_bridge** bridge) {
  if (bridge == nullptr) return null_argument("bridge");
  *bridge = nullptr;
  if (table == nullptr) return null_argument("table");
  return guarded([&] {
    if (!(radius_a > 0) || !(radius_b > 0) || !std::isfinite(radius_a) || !std::isfinite(radius_b))
      throw munsat::InputError("pair radii", fmt::format("({}, {})", radius_a, radius_b), "> 0 (m), finite");
    *bridge = new munsat_bridge{table->lookup.pair(radius_a, radius_b), table->lookup.scene().surface_tension};
  });
}

munsat_status munsat_bridge_rupture_distance(const munsat_bridge* bridge, double* distance) {
  if (bridge == nullptr) return null_argument("bridge");
  if (distance == nullptr) return null_argument("distance");
  *distance = bridge->bridge.rupture_gap_m();
  return MUNSAT_OK;
}

munsat_status munsat_bridge_force(const munsat_bridge* bridge, double gap, double* force) {
  if (bridge == nullptr) return null_argument("bridge");
  if (force == nullptr) return null_argument("force");
  if (check_gap(gap) != MUNSAT_OK) return MUNSAT_ERROR_ARGUMENT;
  *force = bridge->bridge.force_newton(gap);
  return MUNSAT_OK;
}

munsat_status munsat_bridge_force_volume(const munsat_bridge* bridge, double gap, double* force, double* volume) {
  if (bridge == nullptr) return null_argument("bridge");
  if (force == nullptr) return null_argument("force");
  if (volume == nullptr) return null_argument("volume");
  if (check_gap(gap) != MUNSAT_OK) return MUNSAT_ERROR_ARGUMENT;
  bridge->bridge.force_volume(gap, *force, *volume);
  return MUNSAT_OK;
}

munsat_status munsat_bridge_properties(const munsat_bridge* bridge, double gap, munsat_bridge_state* state) {
  if (bridge == nullptr) return null_argument("bridge");
  if (state == nullptr) return null_argument("state");
  if (check_gap(gap) != MUNSAT_OK) return MUNSAT_ERROR_ARGUMENT;
  return guarded([&] {
    const munsat::PairBridge& b = bridge->bridge;
    const munsat::BridgeProperties p = b.properties(gap);
    const double R2 = b.larger_radius_m(), R2_2 = R2 * R2, R2_3 = R2_2 * R2;
    munsat_bridge_state s{};
    b.force_volume(gap, s.force, s.volume);  // the hot-loop values, bitwise
    s.rupture_distance = b.rupture_gap_m();
    s.delta1_deg = p.delta1_deg;
    s.delta2_deg = p.delta2_deg;
    s.mu_Vw[0] = R2_3 * p.mu_Vw.axial;
    s.mu_Vw[1] = R2_3 * p.mu_Vw.transverse;
    s.mu_Ssw[0] = R2_3 * p.mu_Ssw.axial;
    s.mu_Ssw[1] = R2_3 * p.mu_Ssw.transverse;
    s.mu_Saw[0] = R2_2 * p.mu_Saw.axial;
    s.mu_Saw[1] = R2_2 * p.mu_Saw.transverse;
    s.mu_Gamma[0] = R2_2 * p.mu_Gamma.axial;
    s.mu_Gamma[1] = R2_2 * p.mu_Gamma.transverse;
    *state = s;
  });
}

munsat_status munsat_bridge_curve(const munsat_bridge* bridge, munsat_curve* curve) {
  // munsat_curve_force repeats PairBridge::force_newton (PairCurve::locate_segment, Cubic) operation
  // for operation; the segments are read as 8 doubles each
  static_assert(sizeof(munsat::PairCurve::Segment) == 8 * sizeof(double), "Segment: F* and V* cubics, 8 doubles");
  static_assert(std::is_standard_layout_v<munsat::PairCurve::Segment>, "Segment: plain doubles");
  if (bridge == nullptr) return null_argument("bridge");
  if (curve == nullptr) return null_argument("curve");
  const munsat::PairBridge& b = bridge->bridge;
  const munsat::PairCurve& c = b.curve();
  const double R2 = b.larger_radius_m();
  curve->segments = reinterpret_cast<const double*>(c.segments.data());
  curve->rupture_gap_star = c.rupture_gap;
  curve->inv_range = c.inv_range;
  curve->x_max = c.x_max;
  curve->n_seg = c.n_seg;
  curve->last_seg = c.last_seg;
  // the same expressions as PairBridge's constructor (bitwise the same scales)
  curve->inv_r2 = 1.0 / R2;
  curve->force_scale = 2.0 * 3.14159265358979323846 * bridge->surface_tension * R2;
  curve->rupture_distance = b.rupture_gap_m();
  return MUNSAT_OK;
}

void munsat_bridge_close(munsat_bridge* bridge) { delete bridge; }

}  // extern "C"
