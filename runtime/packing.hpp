#pragma once
// Geometric starts of a generate stage (runtime/stages.cpp), both linear in the number of spheres:
//   insert_random: random sequential insertion without overlap in a cubic periodic cell, with a
//                  flat cell list (one head per bin, one link per sphere);
//   quench_packing: uniform random centres in a cubic periodic cell, then a geometric relaxation
//                   that removes every overlap (steepest descent of the harmonic overlap energy,
//                   a soft-sphere quench): reaches porosities far below random insertion's limit.
// Neither is dynamics: no masses, forces or time; the DEM stages that follow do the physics.
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "runtime/dem_state.hpp"

namespace munsat::runtime {

// A uniform double in [0, 1) from the top 53 bits.
inline double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

// Centres (in [0, L)^3) for the radii r, drawn from rng; false when a sphere found no place in
// max_attempts draws. tick(k) is called now and then with the spheres placed so far.
bool insert_random(const std::vector<double>& r, double L, std::mt19937_64& rng, int max_attempts,
                   std::vector<Vec3>& xs, const std::function<void(std::size_t)>& tick);

struct QuenchResult {
  std::vector<Vec3> x;         // centres in [0, L)^3
  std::vector<double> r;       // the radii in the order of x (spatially sorted)
  std::int64_t iterations = 0;
  std::int64_t builds = 0;     // neighbour-list builds
  double max_overlap = 0.0;    // largest (r_i + r_j - d) / (r_i + r_j) at the end, < 0 when converged
  bool converged = false;
};

// The relaxation runs with radii inflated by kQuenchInflation and ends when no inflated pair overlaps
// by more than kQuenchInflation (r_i + r_j): then no true pair overlaps. tick(iteration, c) is called
// every few iterations with the convergence measure c = max inflated overlap / (kQuenchInflation
// (r_i + r_j)), which ends the relaxation below 1.
inline constexpr double kQuenchInflation = 1e-3;
// The smallest porosity a generate stage with method quench accepts (random close packing is ~0.36).
inline constexpr double kQuenchMinPorosity = 0.38;
inline constexpr std::int64_t kQuenchMaxIterations = 200000;
QuenchResult quench_packing(std::vector<double> r, double L, std::mt19937_64& rng, std::int64_t max_iterations,
                        const std::function<void(std::int64_t, double)>& tick);

}  // namespace munsat::runtime
