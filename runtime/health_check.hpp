#pragma once
// The run's health check: a blow-up stops the run at the step it shows, with the step, the
// particle, the likely cause and the key to change (RunFailure, exit status 3), before a
// non-finite state reaches the neighbour list or a checkpoint.
//
// Per step it costs two comparisons: the engine's integration already reduces the largest
// displacement since the last neighbour-list build (Engine::max_disp, non-finite values counted as
// infinite), which stays below skin/2 plus one step's motion in a sound run. The check fails when
//   max_disp is not finite (a non-finite position, velocity or force: they all reach the positions
//   in the step they appear), or
//   max_disp > skin + r_min / 2 (a sphere moved more than half the smallest radius in one step: the
//   contact forces are then no longer resolved and overlaps grow without bound), or
//   the cell matrix is not finite, or inverted (det H <= 0: a strain increment beyond 1 in one step);
// and, whenever the stress sums were computed (output steps), when a sum is not finite. Only then
// are the particles scanned to name the first bad one.
#include <cstdint>
#include <string>

#include "runtime/engine.hpp"

namespace munsat::runtime {

// A warning (empty when none) when a fixed time step exceeds the critical one (Engine::critical_dt(),
// sqrt(m_min / k_max)), naming integrator.dt and the critical value; above twice it (the stability
// limit of the central-difference scheme) the run blows up and check_health() stops it.
std::string check_time_step(const Engine& e, double fixed_dt);

// Throws munsat::RunFailure naming the step, the particle and the cause when the state after the
// last integrate() is not healthy (see above). `sums_fresh`: the last force pass computed the sums.
void check_health(const Engine& e, bool sums_fresh);

}  // namespace munsat::runtime
