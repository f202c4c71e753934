#pragma once
// VTK frames for ParaView (ASCII VTU, written by hand): per frame particles_NNNNNN.vtu and
// contacts_NNNNNN.vtu, in wet scenes also bridges_NNNNNN.vtu; a .pvd collection per kind lists the
// frames with their times. Every file is written whole (FILE.tmp, checked writes, renamed), so a
// frame on disk is complete; a failed write is an IoError naming the file.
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

// A live bridge: pair k, its capillary force magnitude (N; on j it is -force l/|l|, towards i) and
// gap (m; negative: overlap) at the current positions, as the force pass applies it (at contact
// the force at D = 0).
struct BridgeForce {
  std::size_t k;
  double force, gap;
  bool contact;
};
// Every live bridge (bridges at a gap beyond their rupture distance are left out) and the sum of
// the bridge forces on each particle. Empty for a dry scene.
void bridge_forces(const Engine& eng, std::vector<Vec3>& per_particle, std::vector<BridgeForce>& bridges);

// Writes frame number `frame` of the engine's current state into dir and appends time to
// frame_times (the .pvd files list every frame so far). wet: the scene has capillary bridges.
void write_vtk_frame(const Engine& eng, bool wet, const std::string& dir, std::int64_t frame,
                     std::vector<double>& frame_times);

}  // namespace munsat::runtime
