#pragma once
// Pairs of spheres closer than (1 + range) (R_i + R_j), touching or not: a coordination rule of
// its own (output column coordination_near), found by a cell-list search of its own so that it
// does not depend on the Verlet list's skin.
#include <cstdint>

#include "runtime/dem_state.hpp"
#include "runtime/measure.hpp"

namespace munsat::runtime {

// The number of pairs i < j whose centre distance (minimum image in the periodic cell H, columns =
// edge vectors, m) is below (1 + range) (R_i + R_j); range >= 0 (dimensionless).
std::int64_t count_near_pairs(const Particles& p, const Mat3& H, double range);

}  // namespace munsat::runtime
