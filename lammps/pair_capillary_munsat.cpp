#include "pair_capillary_munsat.h"

#include <cmath>
#include <cstring>

#include "comm.h"
#include "error.h"
#include "fix_dummy.h"
#include "input.h"
#include "memory.h"
#include "modify.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "utils.h"
#include "variable.h"

using namespace LAMMPS_NS;

namespace {
std::pair<std::uint64_t, std::uint64_t> radii_key(double a, double b)
{
  const double r1 = a < b ? a : b, r2 = a < b ? b : a;
  std::uint64_t k1, k2;
  std::memcpy(&k1, &r1, sizeof k1);
  std::memcpy(&k2, &r2, sizeof k2);
  return {k1, k2};
}
}    // namespace

PairCapillaryMunsat::PairCapillaryMunsat(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 1;
  no_virial_fdotr_compute = 1;    // forces tallied per pair (ev_tally), as the granular styles
  finitecutflag = 1;
  beyond_contact = 1;             // keep the history of pairs apart (bridges at a gap)
  nondefault_history_transfer = 1;
  // placeholder so that the FixNeighHistory made in init_style keeps the input's fix order
  fix_dummy_ = dynamic_cast<FixDummy *>(
      modify->add_fix("NEIGH_HISTORY_CAPMUNSAT_DUMMY" + std::to_string(instance_me) + " all DUMMY"));
}

PairCapillaryMunsat::~PairCapillaryMunsat()
{
  if (copymode) return;
  if (fix_history_)
    modify->delete_fix("NEIGH_HISTORY_CAPMUNSAT" + std::to_string(instance_me));
  else
    modify->delete_fix("NEIGH_HISTORY_CAPMUNSAT_DUMMY" + std::to_string(instance_me));
  clear_bridges();
  munsat_table_close(table_);
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

void PairCapillaryMunsat::clear_bridges()
{
  for (munsat_bridge *b : handles_) munsat_bridge_close(b);
  handles_.clear();
  curves_.clear();
  contact_force_.clear();
  slots_.clear();
  ++generation_;
  cache_tag_ = comm->me + double(comm->nprocs) * double(generation_);
}

void PairCapillaryMunsat::table_error(const char *what)
{
  error->all(FLERR, fmt::format("pair capillary/munsat: {} (table {}): {}", what, table_path_, munsat_last_error()));
}

void PairCapillaryMunsat::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++) setflag[i][j] = 0;
}

void PairCapillaryMunsat::settings(int narg, char **arg)
{
  if (narg != 4 && narg != 6)
    error->all(FLERR, "Illegal pair_style capillary/munsat command: expected TABLE GAMMA THETA_DEG U_C [method cubic|linear]");
  table_path_ = arg[0];
  gamma_ = utils::numeric(FLERR, arg[1], false, lmp);
  theta_deg_ = utils::numeric(FLERR, arg[2], false, lmp);
  if (!(gamma_ > 0))
    error->all(FLERR, fmt::format("pair capillary/munsat: invalid surface tension GAMMA = {}: > 0 (N/m)", arg[1]));
  if (!(theta_deg_ >= 0 && theta_deg_ < 90))
    error->all(FLERR, fmt::format("pair capillary/munsat: invalid contact angle THETA_DEG = {}: in [0, 90) deg", arg[2]));
  if (std::strncmp(arg[3], "v_", 2) == 0) {
    uc_variable_ = arg[3] + 2;
  } else {
    uc_variable_.clear();
    uc_fixed_ = utils::numeric(FLERR, arg[3], false, lmp);
    if (!(uc_fixed_ > 0))
      error->all(FLERR, fmt::format("pair capillary/munsat: invalid capillary pressure U_C = {}: > 0 (Pa) or v_NAME", arg[3]));
  }
  method_ = MUNSAT_CUBIC;
  if (narg == 6) {
    if (std::strcmp(arg[4], "method") != 0)
      error->all(FLERR, fmt::format("pair capillary/munsat: unknown keyword {}: allowed: method", arg[4]));
    if (std::strcmp(arg[5], "linear") == 0) method_ = MUNSAT_LINEAR;
    else if (std::strcmp(arg[5], "cubic") != 0)
      error->all(FLERR, fmt::format("pair capillary/munsat: invalid method = {}: cubic or linear", arg[5]));
  }
  // a new table or material: reopen at the next init
  clear_bridges();
  munsat_table_close(table_);
  table_ = nullptr;
}

void PairCapillaryMunsat::coeff(int narg, char **arg)
{
  if (narg != 2) error->all(FLERR, "Incorrect args for pair coefficients: pair_coeff * * (capillary/munsat takes no coefficients)");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = (jlo > i ? jlo : i); j <= jhi; j++) {
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients");
}

void PairCapillaryMunsat::open_scene(double rmin, double rmax, double uc)
{
  if (table_ && rmin == scene_rmin_ && rmax == scene_rmax_) {
    if (uc != scene_uc_) {
      clear_bridges();
      if (munsat_table_set_capillary_pressure(table_, uc) != MUNSAT_OK) table_error("new capillary pressure");
    }
  } else {
    clear_bridges();
    munsat_table_close(table_);
    table_ = nullptr;
    munsat_scene s{gamma_, theta_deg_, uc, rmin, rmax, method_};
    if (munsat_table_open(table_path_.c_str(), &s, &table_) != MUNSAT_OK) table_error("cannot open the scene");
  }
  scene_rmin_ = rmin;
  scene_rmax_ = rmax;
  scene_uc_ = uc;
  munsat_table_max_rupture_distance(table_, &max_rupture_);
}

void PairCapillaryMunsat::init_style()
{
  if (!atom->radius_flag) error->all(FLERR, "pair capillary/munsat requires atom attribute radius (atom_style sphere)");
  if (!uc_variable_.empty()) {
    const int ivar = input->variable->find(uc_variable_.c_str());
    if (ivar < 0) error->all(FLERR, fmt::format("pair capillary/munsat: variable {} for U_C does not exist", uc_variable_));
    if (!input->variable->equalstyle(ivar))
      error->all(FLERR, fmt::format("pair capillary/munsat: variable {} for U_C is not equal-style", uc_variable_));
    uc_ = input->variable->compute_equal(ivar);
    if (!(uc_ > 0) || !std::isfinite(uc_))
      error->all(FLERR, fmt::format("pair capillary/munsat: invalid capillary pressure v_{} = {}: > 0 (Pa)", uc_variable_, uc_));
  } else {
    uc_ = uc_fixed_;
  }
  // the scene's radius range: that of the atoms now
  double rmin = 1e300, rmax = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    rmin = std::min(rmin, atom->radius[i]);
    rmax = std::max(rmax, atom->radius[i]);
  }
  double gmin, gmax;
  MPI_Allreduce(&rmin, &gmin, 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&rmax, &gmax, 1, MPI_DOUBLE, MPI_MAX, world);
  if (!(gmax > 0)) error->all(FLERR, "pair capillary/munsat: no atom with a radius > 0");
  open_scene(gmin, gmax, uc_);
  if (neighbor->skin < max_rupture_)
    error->all(FLERR, fmt::format("pair capillary/munsat: neighbor skin = {:.6g} m is below the largest rupture "
                                  "distance {:.6g} m of the scene's pairs (u_c = {:.6g} Pa, radii [{:.6g}, {:.6g}] m): "
                                  "bridges at a gap would leave the size-based neighbour list; use a skin >= {:.6g} "
                                  "(neighbor SKIN bin, with neigh_modify delay 0 every 1 check yes)",
                                  neighbor->skin, max_rupture_, uc_, gmin, gmax, max_rupture_));

#ifdef MUNSAT_LAMMPS_ADD_REQUEST
  neighbor->add_request(this, NeighConst::REQ_SIZE | NeighConst::REQ_HISTORY);
#else
  const int irequest = neighbor->request(this, instance_me);
  neighbor->requests[irequest]->size = 1;
  neighbor->requests[irequest]->history = 1;
#endif

  if (fix_history_ == nullptr) {
    // a granular style listed later under hybrid/overlay would share this size/history list and
    // find its touch bits already consumed by this style's FixNeighHistory (post_neighbor runs
    // in fix order): the contact style must come first
    const std::string dummy = "NEIGH_HISTORY_CAPMUNSAT_DUMMY" + std::to_string(instance_me);
    const int me = modify->find_fix(dummy);
    for (int k = me + 1; k < modify->nfix; k++)
      if (std::strncmp(modify->fix[k]->id, "NEIGH_HISTORY_", 14) == 0 &&
          std::strncmp(modify->fix[k]->id, "NEIGH_HISTORY_CAPMUNSAT", 23) != 0)
        error->all(FLERR, fmt::format("pair capillary/munsat: list it after the contact style with neighbour history "
                                      "in pair_style hybrid/overlay (fix {} comes later)", modify->fix[k]->id));
    const std::string cmd = "NEIGH_HISTORY_CAPMUNSAT" + std::to_string(instance_me) + " all NEIGH_HISTORY " +
                            std::to_string(size_history_);
    fix_history_ = dynamic_cast<FixNeighHistory *>(
        modify->replace_fix(("NEIGH_HISTORY_CAPMUNSAT_DUMMY" + std::to_string(instance_me)).c_str(), cmd, 1));
    fix_history_->pair = this;
    fix_dummy_ = nullptr;
  }
}

double PairCapillaryMunsat::init_one(int i, int j)
{
  if (setflag[i][j] == 0 && setflag[j][i] == 0)
    error->all(FLERR, "pair capillary/munsat: pair_coeff * * is required");
  // the largest pair plus its largest rupture distance (the size list itself reaches radsum + skin)
  return 2.0 * scene_rmax_ + max_rupture_;
}

std::size_t PairCapillaryMunsat::slot_of(double ri, double rj)
{
  const auto key = radii_key(ri, rj);
  auto it = slots_.find(key);
  if (it != slots_.end()) return it->second;
  munsat_bridge *b = nullptr;
  munsat_curve c;
  if (munsat_bridge_open(table_, ri, rj, &b) != MUNSAT_OK || munsat_bridge_curve(b, &c) != MUNSAT_OK)
    error->one(FLERR, fmt::format("pair capillary/munsat: no bridge for radii {:.10g}, {:.10g} m: {}", ri, rj,
                                  munsat_last_error()));
  handles_.push_back(b);
  curves_.push_back(c);
  // munsat_curve_force clamps x = (D*_rupt - D/R2) R2/(d_rupt - d_min) to x_max, and x grows as D
  // falls (also as rounded): from the first D <= 0 where x reaches x_max (D = 0, or, when the
  // rounding of d_rupt/R2 and its inverse range leaves x(0) an ulp short, an overlap of 1e-12 R2),
  // every smaller D gives bitwise the same force
  ContactForce cf{0.0, -HUGE_VAL};
  for (const double d : {0.0, -1e-12 * std::max(ri, rj)})
    if ((c.rupture_gap_star - d * c.inv_r2) * c.inv_range >= c.x_max) {
      cf = {munsat_curve_force(&c, d), d};
      break;
    }
  contact_force_.push_back(cf);
  slots_.emplace(key, handles_.size() - 1);
  return handles_.size() - 1;
}

void PairCapillaryMunsat::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  double **x = atom->x, **f = atom->f;
  double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  int **firstflag = fix_history_->firstflag;
  double **firstvalue = fix_history_->firstvalue;

  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2], ri = radius[i];
    const int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    int *flag = firstflag[i];
    double *hist = firstvalue[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double delx = xi - x[j][0], dely = yi - x[j][1], delz = zi - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double rj = radius[j], radsum = ri + rj;
      double *h = hist + kSizeHistory * jj;
      const bool touching = rsq < radsum * radsum;
      if (h[0] == 0.0 && !touching) continue;
      // 1/r first: the division then runs beside the curve's evaluation instead of after it
      const double r = std::sqrt(rsq), rinv = 1.0 / r;
      const double fpair = bridge_force_over_r(h, touching, r, rinv, r - radsum, ri, rj);
      flag[jj] = h[0] != 0.0;
      if (fpair == 0.0) continue;
      f[i][0] += delx * fpair;
      f[i][1] += dely * fpair;
      f[i][2] += delz * fpair;
      if (newton_pair || j < nlocal) {
        f[j][0] -= delx * fpair;
        f[j][1] -= dely * fpair;
        f[j][2] -= delz * fpair;
      }
      if (evflag) ev_tally(i, j, nlocal, newton_pair, 0.0, 0.0, fpair, delx, dely, delz);
    }
  }
}

double PairCapillaryMunsat::single(int i, int j, int /*itype*/, int /*jtype*/, double rsq, double /*factor_coul*/,
                                   double /*factor_lj*/, double &fforce)
{
  // the force of the pair's bridge, if it holds one (its history flag in i's neighbour list)
  fforce = 0.0;
  bool has_bridge = false;
  if (fix_history_ && list && i < atom->nlocal) {
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++)
      if ((jlist[jj] & NEIGHMASK) == j) {
        has_bridge = fix_history_->firstvalue[i][size_history_ * jj] != 0.0;
        break;
      }
  }
  if (!has_bridge) return 0.0;
  const double ri = atom->radius[i], rj = atom->radius[j];
  const munsat_curve &c = curves_[slot_of(ri, rj)];
  const double r = std::sqrt(rsq), gap = r - (ri + rj);
  if (gap >= c.rupture_distance) return 0.0;
  fforce = -munsat_curve_force(&c, gap) / r;
  return 0.0;
}

void PairCapillaryMunsat::transfer_history(double *source, double *target)
{
  // the same for both partners (not the default's -source): the flag, the slot and its tag
  for (int k = 0; k < kSizeHistory; k++) target[k] = source[k];
}

void *PairCapillaryMunsat::extract(const char *str, int &dim)
{
  dim = 0;
  if (std::strcmp(str, "capillary_pressure") == 0) return (void *) &uc_;
  if (std::strcmp(str, "max_rupture_distance") == 0) return (void *) &max_rupture_;
  return nullptr;
}
