/* pair_style capillary/munsat: liquid-bridge forces from a munsat capillary table.
 *
 *   pair_style capillary/munsat TABLE.h5 GAMMA THETA_DEG U_C [method cubic|linear]
 *   pair_coeff * *
 *
 * GAMMA surface tension (N/m), THETA_DEG contact angle, U_C the capillary pressure (Pa): a number
 * or v_NAME, an equal-style variable evaluated at the start of every run (u_c may change
 * between runs; bridges then at a gap beyond their new rupture distance break, none form at a
 * distance). SI units (units si), atom_style sphere; normally under pair_style hybrid/overlay on
 * top of a granular contact style.
 *
 * A bridge forms when two spheres touch (|l| < R_i + R_j), acts as the central attractive force
 * F(D) = 2 pi gamma R2 F*(D/R2) of the table at the gap D = |l| - R_i - R_j (the force at
 * contact while they overlap) and breaks at D >= d_rupt of the pair; it does not re-form until
 * the pair touches again. The bridge flag is the pair's history (FixNeighHistory), so it moves
 * with the atoms between ranks; newton on and off. Pairs stay in the size-based neighbour list
 * beyond contact only up to the skin: init checks skin >= the scene's largest rupture distance.
 * The scene's radius range (for the table slice) is that of the atoms at the start of a run.
 */
#ifdef PAIR_CLASS
// clang-format off
PairStyle(capillary/munsat,PairCapillaryMunsat);
// clang-format on
#else

#ifndef LMP_PAIR_CAPILLARY_MUNSAT_H
#define LMP_PAIR_CAPILLARY_MUNSAT_H

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "munsat/capillary.h"
#include "pair.h"

namespace LAMMPS_NS {

class PairCapillaryMunsat : public Pair {
 public:
  explicit PairCapillaryMunsat(class LAMMPS *);
  ~PairCapillaryMunsat() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  double single(int, int, int, int, double, double, double, double &) override;
  void transfer_history(double *, double *) override;
  void *extract(const char *, int &) override;

  // For compute capillary/munsat: every bridge of this rank's neighbour list, with the weight of
  // its share of the pair (1, or 1/2 for a pair with a ghost partner under newton off).
  template <class F> void for_each_bridge(F &&f);
  const munsat_bridge *bridge_of(double radius_i, double radius_j) { return handles_[slot_of(radius_i, radius_j)]; }
  double capillary_pressure() const { return uc_; }
  double surface_tension() const { return gamma_; }
  double contact_angle_deg() const { return theta_deg_; }
  double max_rupture_distance() const { return max_rupture_; }
  // per-pair history (the first kSizeHistory values of the pair's FixNeighHistory values): 1.0
  // while the pair holds a bridge, then the slot of its curve in this rank's cache and the cache's
  // tag (rank and generation: a slot is used only on the rank and with the scene it was made for;
  // elsewhere the curve is looked up by the radii), then the curve's force at contact (N) and the
  // gap (m) at and below which the curve gives exactly that force (0 or just below; -inf if
  // none): a touching pair's bridge reads no curve
  static constexpr int kSizeHistory = 5;

 protected:
  void allocate();
  void open_scene(double radius_min, double radius_max, double uc);
  void clear_bridges();
  std::size_t slot_of(double radius_i, double radius_j);
  void table_error(const char *what);
  // The bridge of the pair (i, j) at distance r (gap = r - radsum) with history h, the pair
  // touching or not: forms it at contact, breaks it at d_rupt; F/r of the bridge force on i
  // (attractive: negative, along x_i - x_j), 0 without a bridge.
  inline double bridge_force_over_r(double *h, bool touching, double r, double rinv, double gap, double ri,
                                    double rj);

  int size_history_ = kSizeHistory;    // values per pair in FixNeighHistory (a derived style adds its own after these)

  std::string table_path_, uc_variable_;
  double gamma_ = 0.0, theta_deg_ = 0.0, uc_ = 0.0, uc_fixed_ = 0.0;
  munsat_method method_ = MUNSAT_CUBIC;
  munsat_table *table_ = nullptr;
  double scene_rmin_ = 0.0, scene_rmax_ = 0.0, scene_uc_ = 0.0, max_rupture_ = 0.0;
  struct RadiiHash {
    std::size_t operator()(const std::pair<std::uint64_t, std::uint64_t> &k) const {
      return std::hash<std::uint64_t>()(k.first * 0x9E3779B97F4A7C15ULL ^ k.second);
    }
  };
  // one bridge (curve) per pair of radii, built on first use, in slots; cleared when the scene changes
  std::unordered_map<std::pair<std::uint64_t, std::uint64_t>, std::size_t, RadiiHash> slots_;
  std::vector<munsat_bridge *> handles_;
  std::vector<munsat_curve> curves_;
  struct ContactForce {
    double force, gap_max;    // F (N) at every gap <= gap_max (m)
  };
  std::vector<ContactForce> contact_force_;    // per slot
  long generation_ = 1;
  double cache_tag_ = -1.0;   // comm->me + nprocs * generation_ (>= 1; 0 in a history means no slot)
  class FixDummy *fix_dummy_ = nullptr;
  class FixNeighHistory *fix_history_ = nullptr;
};

}    // namespace LAMMPS_NS

#include "atom.h"
#include "fix_neigh_history.h"
#include "force.h"
#include "neigh_list.h"

namespace LAMMPS_NS {

inline double PairCapillaryMunsat::bridge_force_over_r(double *h, bool touching, double r, double rinv, double gap,
                                                       double ri, double rj)
{
  if (h[0] == 0.0) {
    if (!touching) return 0.0;
    h[0] = 1.0;    // touching: a bridge forms
    h[2] = 0.0;    // no slot yet
  }
  if (h[2] != cache_tag_) {    // the curve's slot on this rank, for this scene
    const std::size_t slot = slot_of(ri, rj);
    h[1] = double(slot);
    h[2] = cache_tag_;
    h[3] = contact_force_[slot].force;
    h[4] = contact_force_[slot].gap_max;
  }
  if (gap <= h[4]) return -h[3] * rinv;    // touching: the force at contact
  const munsat_curve &c = curves_[std::size_t(h[1])];
  if (gap >= c.rupture_distance) {    // rupture: no force, no bridge until the pair touches again
    h[0] = h[1] = h[2] = h[3] = h[4] = 0.0;
    return 0.0;
  }
  return -munsat_curve_force(&c, gap) * rinv;
}

template <class F> void PairCapillaryMunsat::for_each_bridge(F &&f)
{
  double **x = atom->x;
  double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  const int newton = force->newton_pair;
  double **firstvalue = fix_history_->firstvalue;
  const int stride = size_history_;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    const double *hist = firstvalue[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      if (hist[stride * jj] == 0.0) continue;
      const int j = jlist[jj] & NEIGHMASK;
      const double weight = (newton || j < nlocal) ? 1.0 : 0.5;
      f(i, j, x[i], x[j], radius[i], radius[j], weight);
    }
  }
}

}    // namespace LAMMPS_NS

#endif
#endif
