#pragma once
// Capillary law "table" (wet scenes): liquid bridges whose force comes from the Laplace-Young
// table (common/table_lookup.hpp). What the kernel does with it (runtime/force_pass_kernel.hpp):
//   * a pair that touches and has no bridge forms one (form_on_contact): its PairBridge from
//     lookup->pair(R_i, R_j) (Pairs::set_bridge);
//   * a pair with a bridge gets the central attractive force F = 2 pi gamma R2 F*(D), with the
//     gap D = |l| - R_i - R_j (while the spheres overlap, D < 0, the curve is evaluated at
//     contact) -- the force on j is -F n (n from i to j), on i +F n, added to the contact forces;
//   * at a gap D >= d_rupt of that pair the bridge is removed: rupture exactly at d_rupt, and
//     nothing re-forms until the pair touches again.
// The per-pair state (Pairs::capillary, a CapillaryPairs) is carried over by pair identity at
// every Verlet-list rebuild like the shear history; checkpoints store only the flag
// Pairs::bridge and the bridges are rebuilt from the lookup on resume (WetCoupling). The range
// beyond contact (the largest rupture distance of the scene) is set by WetCoupling through
// Engine::set_capillary_range.
#include <utility>
#include <vector>

#include "common/table_lookup.hpp"

namespace munsat::runtime {

// The hot part of a PairBridge for the kernel's bridges at a gap, with the segment used in the
// previous step (`hint`) so the kernel can prefetch both (the hot state when the pair pass meets
// the bridge, its segment when the block is flushed, then the force): with a continuous radius
// distribution every pair has its own curve, and the two dependent cache misses (PairBridge, then
// its segment) dominate the wet step. force() is PairBridge::force_newton (the same
// PairCurve::force_newton_at, bitwise the same value: tested).
// 64 bytes, one cache line (alignas): the number of segments is not stored but is last_seg + 1
// (PairCurve: n_seg = n_gap - 1, last_seg = n_gap - 2), converted exactly to the same double.
struct alignas(64) BridgeHot {
  const munsat::PairCurve::Segment* seg = nullptr;
  double rupt_star = 0, inv_range = 0, x_max = 1, inv_r2 = 0, force_scale = 0, rupture_gap_m = 0;
  int last_seg = 0, hint = 0;
  static BridgeHot of(const munsat::PairBridge& b) {
    const munsat::PairCurve& c = b.curve();
    BridgeHot h;
    h.seg = c.segments.data();
    h.rupt_star = c.rupture_gap; h.inv_range = c.inv_range; h.x_max = c.x_max;
    h.last_seg = c.last_seg;
    h.inv_r2 = b.inverse_larger_radius();
    h.force_scale = b.force_scale();
    h.rupture_gap_m = b.rupture_gap_m();
    return h;
  }
  bool ruptured(double gap_m) const { return gap_m >= rupture_gap_m; }
  double n_seg() const { return static_cast<double>(last_seg + 1); }
  double force(double gap_m) {
    return munsat::PairCurve::force_newton_at(seg, gap_m * inv_r2, rupt_star, inv_range, x_max, n_seg(), last_seg,
                                              force_scale, hint);
  }
};
static_assert(sizeof(BridgeHot) == 64, "BridgeHot: one cache line");

// The capillary state of the pairs, one entry per pair of the list: the PairBridge (owner of the
// curve; properties for output) and two caches the kernel reads, written only by set / clear:
// the bridge's force at contact (8 bytes per pair, read for every touching pair) and its
// BridgeHot (read for the bridges at a gap). Empty in dry scenes.
struct CapillaryPairs {
  std::vector<munsat::PairBridge> bridge;
  std::vector<double> force_at_contact;  // N; 0 without a bridge
  std::vector<BridgeHot> hot;
  std::size_t size() const { return bridge.size(); }
  void resize(std::size_t n) { bridge.resize(n); force_at_contact.resize(n, 0.0); hot.resize(n); }
  void set(std::size_t k, munsat::PairBridge b) {
    bridge[k] = std::move(b);
    force_at_contact[k] = bridge[k].force_newton(0.0);
    hot[k] = BridgeHot::of(bridge[k]);
  }
  void clear(std::size_t k) {
    bridge[k] = munsat::PairBridge{};
    force_at_contact[k] = 0.0;
    hot[k] = BridgeHot{};
  }
  // entry `to` of this from entry `from` of the old list (the bridge survives a rebuild)
  void carry(std::size_t to, const CapillaryPairs& old, std::size_t from) {
    bridge[to] = old.bridge[from];
    force_at_contact[to] = old.force_at_contact[from];
    hot[to] = old.hot[from];
  }
};

struct TableCapillary {
  static constexpr const char* name = "table";
  static constexpr bool active = true;
  const munsat::SceneLookup* lookup = nullptr;  // owned by WetCoupling (runtime/wet_coupling.hpp)
  bool form_on_contact = true;
};

}  // namespace munsat::runtime
