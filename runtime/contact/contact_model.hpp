#pragma once
// A contact law composed of four sub-models (LAMMPS GRANULAR's one class per physical sub-model,
// MercuryDPM's Interaction<Normal, Friction, Adhesive>), resolved at compile time: the force pass
// is a template over the ContactModel, so there is no virtual call per contact.
//
// Order of the parts for a pair in contact, per step (runtime/force_pass_kernel.hpp):
//   1. geometry: branch vector l (periodic shift included), n = l/|l| from i to j,
//      overlap delta = r_i + r_j - |l| > 0;
//   2. the tangential and rolling histories are turned with the contact (n_prev -> n, then the
//      twist about n by dt/2 n.(w_i + w_j)), by the kernel, for every law alike;
//   3. Normal:     F_n = force(coef, delta), its tangent stiffness k_n = stiffness(coef, delta);
//   4. Tangential: update(k_n, v_t, dt, F_n, history) -> shear force F_s on j;
//   5. Rolling:    update(k_n, R_r, w_i - w_j, n, dt, F_n, history) -> moment M_r on i (-M_r on j);
//   6. Capillary:  the bridge force at contact, -F_cap n on j, added to F_n n + F_s.
// The force on j is f = (F_n - F_cap) n + F_s, on i -f; the torques are -(r_i - delta/2) n x F_s + M_r
// on i and -(r_j - delta/2) n x F_s - M_r on j. A pair with a bridge but not in contact gets only
// the capillary force (runtime/contact/capillary_table.hpp).
//
// What each sub-model declares (the files in this folder; laws.hpp lists them):
//   name                    its value of the scene key that selects it (material.normal, ...)
//   params                  the [material] keys it reads: default, range, wording (ParamSpec)
//   Law(MaterialValues)     coefficients read and checked once
//   history                 documented in the file; stored per pair in Pairs (fs: tangential,
//                           rolling: rolling), carried over list rebuilds and checkpointed
//   critical_stiffness(..)  its stiffness for the automatic time step (Engine::critical_dt)
//   active (rolling, capillary)  false: compiled out of the kernel
// Conventions (YADE's ScGeom): n from i to j; f the force ON j BY i; F_s rotated with the contact.
#include "runtime/contact/capillary_none.hpp"
#include "runtime/contact/capillary_table.hpp"
#include "runtime/contact/normal_hertz.hpp"
#include "runtime/contact/normal_linear.hpp"
#include "runtime/contact/rolling_epsd.hpp"
#include "runtime/contact/rolling_none.hpp"
#include "runtime/contact/tangential_linear.hpp"
#include "runtime/contact/tangential_mindlin.hpp"

namespace munsat::runtime {

template <class Normal, class Tangential, class Rolling, class Capillary>
struct ContactModel {
  using normal_type = Normal;
  using tangential_type = Tangential;
  using rolling_type = Rolling;
  using capillary_type = Capillary;
  Normal normal;
  Tangential tangential;
  Rolling rolling;
  Capillary capillary;
};

}  // namespace munsat::runtime
