#pragma once
// The Verlet list: pairs within r_i + r_j + gap + skin, built with cell lists in reduced
// coordinates (bin widths from the cell's face distances, so sheared cells are handled), rebuilt
// when 2 max|fluct. displacement| + ||H H_build^{-1} - I||_F (2 r_max + gap + skin) > skin, which
// bounds every pair's change of distance since the build (the list stays exact). Spheres are
// sorted spatially (by bin) at every build; the pairs' history (contact, bridge) is carried over
// by pair identity. Cells narrower than 3 bins use an all-pairs search (small test systems).
#include <array>
#include <cstdint>

#include "runtime/contact/laws.hpp"
#include "runtime/dem_state.hpp"

namespace munsat::runtime {

struct ListBuild {
  double gap = 0.0;     // interaction range beyond contact of every pair (m)
  double bridge_gap = 0.0;  // range of a pair that carries a capillary bridge (m, >= gap; wet)
  double skin = 0.0;    // (m)
  double r_max = 0.0;   // largest radius (m)
  bool wet = false;     // size (and carry) the capillary state
  bool rolling = false; // size (and carry) the rolling history
};

// Rebuilds the list for cell H: wraps the spheres into the primary cell, sorts them spatially
// (permuting every per-sphere array), finds the pairs, carries their history over, stores the
// normal law's pair coefficient and indexes the pairs (index_pairs); sets p.sref to the positions.
void build_pairs(Particles& p, Pairs& pairs, const Mat3& H, const ListBuild& b, const ContactLaws& laws);

// CSR and force-pass layout from pairs.i / pairs.j (after a build or a restore), for n spheres.
void index_pairs(std::size_t n, Pairs& pairs);

// Whether the list may miss a pair: the bound above, with the cell H_build of the last build.
bool list_invalid(const Mat3& H, const Mat3& H_build, double max_disp, const ListBuild& b);

// Pairs per fixed chunk of spheres, the weights of split_chunks (runtime/chunk_split.hpp).
std::array<std::int64_t, kPartChunks> chunk_weights(const Pairs& pairs);

}  // namespace munsat::runtime
