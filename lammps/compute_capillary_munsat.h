/* compute ID GROUP capillary/munsat: the muUNSAT capillary measurements of the bridges of
 * pair_style capillary/munsat (alone or under hybrid/overlay) or gran/hooke/history/capillary/munsat,
 * reduced over all ranks.
 *
 * Global vector (SI units; stresses compression positive, (1/V) sum f (x) l with f the force on
 * j by i and l = x_j - x_i, V the box volume; components xx yy zz xy xz yz):
 *   1 bridges              number of bridges (pairs flagged and closer than their d_rupt)
 *   2 water volume         sum of bridge volumes (m^3)
 *   3 S_r                  water volume / (V - sum 4/3 pi R^3)
 *   4 u_c                  the capillary pressure of the current run (Pa)
 *   5-10  sigma_cap        Eq. 5 from the bridge forces and the real branch vectors
 *   11-16 sigma_cap_bridge Eq. 5 with |l| = R1 + R2 + max(D, 0), the bridge's own length
 *   17-22 sigma_cap_eq4    Eq. 4: -(1/V) sum [u_c (mu_Vw + mu_Ssw) + gamma (mu_Saw + mu_Gamma)]
 *   23    rel_eq4_eq5      ||Eq. 4 - Eq. 5 (bridge length)||_F / ||Eq. 5 (bridge length)||_F
 * Evaluated at the positions of the output step (ghost positions refreshed first), bridge by
 * bridge from the table, as munsat-run's measurement; the group is ignored (all bridges count).
 */
#ifdef COMPUTE_CLASS
// clang-format off
ComputeStyle(capillary/munsat,ComputeCapillaryMunsat);
// clang-format on
#else

#ifndef LMP_COMPUTE_CAPILLARY_MUNSAT_H
#define LMP_COMPUTE_CAPILLARY_MUNSAT_H

#include "compute.h"

namespace LAMMPS_NS {

class ComputeCapillaryMunsat : public Compute {
 public:
  ComputeCapillaryMunsat(class LAMMPS *, int, char **);
  ~ComputeCapillaryMunsat() override;
  void init() override;
  void compute_vector() override;

  static constexpr int kSize = 23;

 private:
  class PairCapillaryMunsat *pair_ = nullptr;
};

}    // namespace LAMMPS_NS

#endif
#endif
