#pragma once
// VTK frames for ParaView (ASCII VTU, written by hand): per frame particles_NNNNNN.vtu and
// contacts_NNNNNN.vtu, in wet scenes also bridges_NNNNNN.vtu; a .pvd collection per kind lists the
// frames with their times.
//   particles: radius, id, velocity (affine part included), force (contact sum); wet scenes also
//              capillary_force, the sum of the bridge forces on the sphere (at contact and at a gap)
//   contacts:  one line per contact from sphere i to i + l (periodic contacts stick out of the
//              cell): normal_force, force (normal + shear, on j)
//   bridges:   one line per bridge at a gap (the bridges at contact are on the contact lines):
//              capillary_force (magnitude, N), force (on j, towards i), gap (m)
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/engine.hpp"

namespace munsat::runtime {

// Writes frame number `frame` of the engine's current state into dir and appends time to
// frame_times (the .pvd files list every frame so far). wet: the scene has capillary bridges.
void write_vtk_frame(const Engine& eng, bool wet, const std::string& dir, std::int64_t frame,
                     std::vector<double>& frame_times);

}  // namespace munsat::runtime
