#pragma once
// The wet capillary sub-model of ContactModel<Normal, Tangential, Capillary> (issue 5).
//
// TableCapillary plugs into the slot that NoCapillary fills for dry scenes. The engine's pair
// kernel is a template over the model: with TableCapillary it is instantiated a second time
// (WetLinearModel), so a dry run never sees a capillary branch and a wet run has no virtual call
// per contact per step. What the kernel does with it (runtime/engine.cpp, force_kernel):
//   * a pair that touches and has no bridge forms one: Pairs::pb[k] = lookup->pair(R_i, R_j),
//     Pairs::bridge[k] = 1 (form_on_contact);
//   * a pair with a bridge gets the central attractive force F = 2 pi gamma R2 F*(gap), with the
//     gap D = |l| - R_i - R_j (while overlapping, D < 0, the lookup evaluates at contact) --
//     the force on j is -F n (n from i to j), on i +F n, added to the contact forces;
//   * at a gap D >= d_rupt of that pair the bridge is removed (bridge[k] = 0, pb[k] reset):
//     rupture exactly at d_rupt, and nothing re-forms until the pair touches again.
// The per-pair state is the PairBridge (curve pointer and scales) in Pairs::pb, carried over by
// pair identity at every Verlet-list rebuild like the shear history; checkpoints store only the
// flag Pairs::bridge and the PairBridge is rebuilt from the lookup on resume (WetCoupling).
#include "common/table_lookup.hpp"
#include "runtime/models.hpp"

namespace munsat::runtime {

// The hot part of a PairBridge for the kernel's bridges at a gap, with the segment used in the
// previous step (`hint`) so the kernel can prefetch both (the hot state when the pair pass meets
// the bridge, its segment when the block is flushed, then the force; engine.cpp): with a continuous
// radius distribution every pair has its own curve, and the two dependent cache misses
// (PairBridge, then its segment) dominated the wet step. force() is PairBridge::force_newton
// (same formula and operation order, bitwise the same value: tested).
// 64 bytes, one cache line (alignas): the number of segments is not stored but is last_seg + 1
// (PairCurve: n_seg = n_gap - 1, last_seg = n_gap - 2), converted exactly to the same double.
struct alignas(64) BridgeHot {
  const munsat::PairCurve::Segment* seg = nullptr;
  double rupt_star = 0, inv_range = 0, x_max = 1, inv_r2 = 0, force_scale = 0, rupture_gap_m = 0;
  int last_seg = 0, hint = 0;
  static BridgeHot of(const munsat::PairBridge& b, double surface_tension) {
    const munsat::PairCurve& c = b.curve();
    const double R2 = b.larger_radius_m();
    BridgeHot h;
    h.seg = c.segments.data();
    h.rupt_star = c.rupture_gap; h.inv_range = c.inv_range; h.x_max = c.x_max;
    h.last_seg = c.last_seg;
    h.inv_r2 = 1.0 / R2;
    h.force_scale = 2.0 * 3.14159265358979323846 * surface_tension * R2;
    h.rupture_gap_m = c.rupture_gap * R2;
    return h;
  }
  bool ruptured(double gap_m) const { return gap_m >= rupture_gap_m; }
  double n_seg() const { return static_cast<double>(last_seg + 1); }
  double force(double gap_m) {
    int i;
    double t;
    munsat::PairCurve::locate_segment(gap_m * inv_r2, rupt_star, inv_range, x_max, n_seg(), last_seg, i, t);
    hint = i;
    return force_scale * seg[i].force(t);
  }
};
static_assert(sizeof(BridgeHot) == 64, "BridgeHot: one cache line");

struct TableCapillary {
  static constexpr bool active = true;
  const munsat::SceneLookup* lookup = nullptr;  // owned by WetCoupling (runtime/wet_coupling.hpp)
  bool form_on_contact = true;
};

using WetLinearModel = ContactModel<LinearNormal, CoulombTangential, TableCapillary>;

}  // namespace munsat::runtime
