#pragma once
// Shared by the tests that build a DEM engine by hand: spheres at physical positions in an
// orthogonal periodic cell, and a sphere's index from its id (the engine reorders its arrays).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "runtime/engine.hpp"

namespace munsat::testing {

// An engine with the parameters ep, an orthogonal cell of edge lengths `edges` (m) and spheres of
// radii r (m) at the physical positions x (m); its time step set from the parameters.
inline runtime::Engine engine_in_cell(const runtime::EngineParams& ep, const runtime::Vec3& edges,
                                      const std::vector<runtime::Vec3>& x, const std::vector<double>& r) {
  runtime::Engine e;
  e.set_params(ep);
  e.H = edges.asDiagonal();
  for (std::size_t k = 0; k < x.size(); ++k)
    e.edit_particles().add(runtime::Vec3(x[k][0] / edges[0], x[k][1] / edges[1], x[k][2] / edges[2]), r[k], ep.density,
            static_cast<std::int64_t>(k));
  e.update_dt();
  return e;
}

// The index of the sphere with this id (SIZE_MAX when there is none).
inline std::size_t index_of_id(const runtime::Engine& e, std::int64_t id) {
  for (std::size_t k = 0; k < e.size(); ++k)
    if (e.particles().id[k] == id) return k;
  return SIZE_MAX;
}

}  // namespace munsat::testing
