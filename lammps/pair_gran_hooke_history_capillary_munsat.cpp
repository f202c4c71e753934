#include "pair_gran_hooke_history_capillary_munsat.h"

#include <cmath>
#include <cstring>

#include "comm.h"
#include "error.h"
#include "modify.h"
#include "update.h"
#include "utils.h"

using namespace LAMMPS_NS;

PairGranHookeHistoryCapillaryMunsat::PairGranHookeHistoryCapillaryMunsat(LAMMPS *lmp) : PairCapillaryMunsat(lmp)
{
  size_history_ = kSizeHistory + 3;
}

void PairGranHookeHistoryCapillaryMunsat::settings(int narg, char **arg)
{
  if (narg != 10 && narg != 12)
    error->all(FLERR, "Illegal pair_style gran/hooke/history/capillary/munsat command: expected KN KT GAMMAN GAMMAT "
                      "XMU DAMPFLAG TABLE GAMMA THETA_DEG U_C [method cubic|linear]");
  kn_ = utils::numeric(FLERR, arg[0], false, lmp);
  kt_ = std::strcmp(arg[1], "NULL") == 0 ? kn_ * 2.0 / 7.0 : utils::numeric(FLERR, arg[1], false, lmp);
  gamman_ = utils::numeric(FLERR, arg[2], false, lmp);
  gammat_ = std::strcmp(arg[3], "NULL") == 0 ? 0.5 * gamman_ : utils::numeric(FLERR, arg[3], false, lmp);
  xmu_ = utils::numeric(FLERR, arg[4], false, lmp);
  const int dampflag = utils::inumeric(FLERR, arg[5], false, lmp);
  const auto bad = [&](const char *key, const char *value, const char *range) {
    error->all(FLERR, fmt::format("pair gran/hooke/history/capillary/munsat: invalid {} = {}: {}", key, value, range));
  };
  if (!(kn_ >= 0)) bad("KN", arg[0], ">= 0 (N/m)");
  if (!(kt_ >= 0)) bad("KT", arg[1], ">= 0 (N/m) or NULL");
  if (!(gamman_ >= 0)) bad("GAMMAN", arg[2], ">= 0 (1/s)");
  if (!(gammat_ >= 0)) bad("GAMMAT", arg[3], ">= 0 (1/s) or NULL");
  if (!(xmu_ >= 0 && xmu_ <= 10000)) bad("XMU", arg[4], "in [0, 10000]");
  if (dampflag != 0 && dampflag != 1) bad("DAMPFLAG", arg[5], "0 or 1");
  if (dampflag == 0) gammat_ = 0.0;
  PairCapillaryMunsat::settings(narg - 6, arg + 6);
}

void PairGranHookeHistoryCapillaryMunsat::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "pair gran/hooke/history/capillary/munsat requires atom attributes radius, rmass (atom_style sphere)");
  if (comm->ghost_velocity == 0)
    error->all(FLERR, "pair gran/hooke/history/capillary/munsat requires ghost atoms to store velocity (comm_modify vel yes)");
  for (int k = 0; k < modify->nfix; k++) {
    if (std::strcmp(modify->fix[k]->style, "freeze") == 0 || modify->fix[k]->rigid_flag)
      error->all(FLERR, fmt::format("pair gran/hooke/history/capillary/munsat: fix {} ({}) is not supported "
                                    "(frozen atoms and rigid bodies: use gran/hooke/history with capillary/munsat under hybrid/overlay)",
                                    modify->fix[k]->id, modify->fix[k]->style));
  }
  dt_ = update->dt;
  PairCapillaryMunsat::init_style();
}

void PairGranHookeHistoryCapillaryMunsat::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  const bool history_update = !update->setupflag;    // setup forces leave the tangential history as it is
  double **x = atom->x, **v = atom->v, **f = atom->f, **omega = atom->omega, **torque = atom->torque;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  int **firstflag = fix_history_->firstflag;
  double **firstvalue = fix_history_->firstvalue;
  const int stride = size_history_;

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
      double *h = hist + stride * jj;
      double *shear = h + kShear;
      const bool touching = rsq < radsum * radsum;
      if (!touching) {
        shear[0] = shear[1] = shear[2] = 0.0;
        if (h[0] == 0.0) {    // apart, no bridge
          flag[jj] = 0;
          continue;
        }
      }
      const double r = std::sqrt(rsq), rinv = 1.0 / r;
      double ccel = 0.0, fs1 = 0.0, fs2 = 0.0, fs3 = 0.0;
      if (touching) {
        // Hookean contact: normal spring and damping; tangential spring with history, damping and
        // Coulomb cap at XMU times the normal force
        const double rsqinv = 1.0 / rsq;
        const double vr1 = v[i][0] - v[j][0], vr2 = v[i][1] - v[j][1], vr3 = v[i][2] - v[j][2];
        const double vnnr = vr1 * delx + vr2 * dely + vr3 * delz;
        const double vt1 = vr1 - delx * vnnr * rsqinv, vt2 = vr2 - dely * vnnr * rsqinv, vt3 = vr3 - delz * vnnr * rsqinv;
        const double wr1 = (ri * omega[i][0] + rj * omega[j][0]) * rinv;
        const double wr2 = (ri * omega[i][1] + rj * omega[j][1]) * rinv;
        const double wr3 = (ri * omega[i][2] + rj * omega[j][2]) * rinv;
        const double meff = rmass[i] * rmass[j] / (rmass[i] + rmass[j]);
        ccel = kn_ * (radsum - r) * rinv - meff * gamman_ * vnnr * rsqinv;
        // relative velocity of the contact point
        const double vtr1 = vt1 - (delz * wr2 - dely * wr3);
        const double vtr2 = vt2 - (delx * wr3 - delz * wr1);
        const double vtr3 = vt3 - (dely * wr1 - delx * wr2);
        if (history_update) {
          shear[0] += vtr1 * dt_;
          shear[1] += vtr2 * dt_;
          shear[2] += vtr3 * dt_;
        }
        const double shrmag = std::sqrt(shear[0] * shear[0] + shear[1] * shear[1] + shear[2] * shear[2]);
        // keep the displacement in the tangent plane
        const double rsht = (shear[0] * delx + shear[1] * dely + shear[2] * delz) * rsqinv;
        if (history_update) {
          shear[0] -= rsht * delx;
          shear[1] -= rsht * dely;
          shear[2] -= rsht * delz;
        }
        const double mgt = meff * gammat_;
        fs1 = -(kt_ * shear[0] + mgt * vtr1);
        fs2 = -(kt_ * shear[1] + mgt * vtr2);
        fs3 = -(kt_ * shear[2] + mgt * vtr3);
        const double fs = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
        const double fn = xmu_ * std::fabs(ccel * r);
        if (fs > fn) {    // sliding: the spring stretched back to the cap
          if (shrmag != 0.0) {
            const double scale = fn / fs;
            shear[0] = scale * (shear[0] + mgt * vtr1 / kt_) - mgt * vtr1 / kt_;
            shear[1] = scale * (shear[1] + mgt * vtr2 / kt_) - mgt * vtr2 / kt_;
            shear[2] = scale * (shear[2] + mgt * vtr3 / kt_) - mgt * vtr3 / kt_;
            fs1 *= scale;
            fs2 *= scale;
            fs3 *= scale;
          } else {
            fs1 = fs2 = fs3 = 0.0;
          }
        }
        const double tor1 = rinv * (dely * fs3 - delz * fs2);
        const double tor2 = rinv * (delz * fs1 - delx * fs3);
        const double tor3 = rinv * (delx * fs2 - dely * fs1);
        torque[i][0] -= ri * tor1;
        torque[i][1] -= ri * tor2;
        torque[i][2] -= ri * tor3;
        if (newton_pair || j < nlocal) {
          torque[j][0] -= rj * tor1;
          torque[j][1] -= rj * tor2;
          torque[j][2] -= rj * tor3;
        }
      }
      // the bridge: central, on top of the contact's normal force
      const double fcap = bridge_force_over_r(h, touching, r, rinv, r - radsum, ri, rj);
      flag[jj] = touching || h[0] != 0.0;
      const double fx = delx * ccel + fs1 + delx * fcap;
      const double fy = dely * ccel + fs2 + dely * fcap;
      const double fz = delz * ccel + fs3 + delz * fcap;
      f[i][0] += fx;
      f[i][1] += fy;
      f[i][2] += fz;
      if (newton_pair || j < nlocal) {
        f[j][0] -= fx;
        f[j][1] -= fy;
        f[j][2] -= fz;
      }
      if (evflag) ev_tally_xyz(i, j, nlocal, newton_pair, 0.0, 0.0, fx, fy, fz, delx, dely, delz);
    }
  }
}

double PairGranHookeHistoryCapillaryMunsat::single(int i, int j, int itype, int jtype, double rsq, double factor_coul,
                                                   double factor_lj, double &fforce)
{
  PairCapillaryMunsat::single(i, j, itype, jtype, rsq, factor_coul, factor_lj, fforce);    // the bridge
  const double radsum = atom->radius[i] + atom->radius[j];
  if (rsq >= radsum * radsum) return 0.0;
  const double r = std::sqrt(rsq), rinv = 1.0 / r, rsqinv = 1.0 / rsq;
  double **x = atom->x, **v = atom->v;
  const double delx = x[i][0] - x[j][0], dely = x[i][1] - x[j][1], delz = x[i][2] - x[j][2];
  const double vnnr = (v[i][0] - v[j][0]) * delx + (v[i][1] - v[j][1]) * dely + (v[i][2] - v[j][2]) * delz;
  const double meff = atom->rmass[i] * atom->rmass[j] / (atom->rmass[i] + atom->rmass[j]);
  fforce += kn_ * (radsum - r) * rinv - meff * gamman_ * vnnr * rsqinv;
  return 0.0;
}

void PairGranHookeHistoryCapillaryMunsat::transfer_history(double *source, double *target)
{
  // the bridge's values are the pair's; the tangential displacement is seen from the partner
  PairCapillaryMunsat::transfer_history(source, target);
  for (int k = kShear; k < kShear + 3; k++) target[k] = -source[k];
}
