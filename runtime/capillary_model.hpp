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

struct TableCapillary {
  static constexpr bool active = true;
  const munsat::SceneLookup* lookup = nullptr;  // owned by WetCoupling (runtime/wet_coupling.hpp)
  bool form_on_contact = true;
};

using WetLinearModel = ContactModel<LinearNormal, CoulombTangential, TableCapillary>;

}  // namespace munsat::runtime
