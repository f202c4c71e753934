/* pair_style gran/hooke/history/capillary/munsat: the contact law of gran/hooke/history and the
 * liquid bridges of capillary/munsat in one pass over the neighbour list.
 *
 *   pair_style gran/hooke/history/capillary/munsat KN KT GAMMAN GAMMAT XMU DAMPFLAG TABLE GAMMA THETA_DEG U_C [method cubic|linear]
 *   pair_coeff * *
 *
 * The first six arguments are gran/hooke/history's (KN, KT (N/m; NULL: 2/7 KN), GAMMAN, GAMMAT
 * (1/s; NULL: GAMMAN/2), XMU, DAMPFLAG 0|1), the rest capillary/munsat's. The forces are those of
 *   pair_style hybrid/overlay gran/hooke/history KN KT GAMMAN GAMMAT XMU DAMPFLAG capillary/munsat TABLE GAMMA THETA_DEG U_C
 * (equal to rounding: the two forces on a pair are added before they are added to the atoms): a
 * Hookean normal spring with normal damping, a tangential spring with history and damping capped
 * by XMU times the contact's normal force (the bridge force does not enter the cap), and the
 * bridge's central force of capillary/munsat, which forms at contact, acts up to d_rupt and
 * breaks there. One pass reads each pair's positions once and one FixNeighHistory keeps both
 * histories (the bridge's, then the tangential displacement). Requires atom_style sphere (radius,
 * rmass), comm_modify vel yes; no fix freeze or rigid bodies. compute capillary/munsat works with
 * it as with capillary/munsat. single(): the central force of the pair (Hookean normal force with
 * its damping, plus the bridge), no tangential part.
 */
#ifdef PAIR_CLASS
// clang-format off
PairStyle(gran/hooke/history/capillary/munsat,PairGranHookeHistoryCapillaryMunsat);
// clang-format on
#else

#ifndef LMP_PAIR_GRAN_HOOKE_HISTORY_CAPILLARY_MUNSAT_H
#define LMP_PAIR_GRAN_HOOKE_HISTORY_CAPILLARY_MUNSAT_H

#include "pair_capillary_munsat.h"

namespace LAMMPS_NS {

class PairGranHookeHistoryCapillaryMunsat : public PairCapillaryMunsat {
 public:
  explicit PairGranHookeHistoryCapillaryMunsat(class LAMMPS *);
  void compute(int, int) override;
  void settings(int, char **) override;
  void init_style() override;
  double single(int, int, int, int, double, double, double, double &) override;
  void transfer_history(double *, double *) override;

  // after the bridge's values: the tangential (shear) displacement, 3 values (m)
  static constexpr int kShear = kSizeHistory;

 private:
  double kn_ = 0.0, kt_ = 0.0, gamman_ = 0.0, gammat_ = 0.0, xmu_ = 0.0, dt_ = 0.0;
};

}    // namespace LAMMPS_NS

#endif
#endif
