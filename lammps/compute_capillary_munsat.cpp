#include "compute_capillary_munsat.h"

#include <cmath>

#include "comm.h"
#include "domain.h"
#include "error.h"
#include "pair_capillary_munsat.h"
#include "update.h"

using namespace LAMMPS_NS;

namespace {
constexpr double kPi = 3.14159265358979323846;
// accumulated sums (one rank's share): count, water volume, solid volume, then 3 x 6 tensors
enum { kCount, kWater, kSolid, kEq5, kEq5b = kEq5 + 6, kEq4 = kEq5b + 6, kNSum = kEq4 + 6 };

// adds w (a nn + b (I - nn)) to t (xx yy zz xy xz yz)
void add_axial(double *t, const double n[3], double a, double b, double w)
{
  const int p[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  for (int k = 0; k < 6; k++) {
    const double nn = n[p[k][0]] * n[p[k][1]];
    t[k] += w * (a * nn + b * ((k < 3 ? 1.0 : 0.0) - nn));
  }
}

double frobenius(const double *t)
{
  return std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2] + 2.0 * (t[3] * t[3] + t[4] * t[4] + t[5] * t[5]));
}
}    // namespace

ComputeCapillaryMunsat::ComputeCapillaryMunsat(LAMMPS *lmp, int narg, char **arg) : Compute(lmp, narg, arg)
{
  if (narg != 3) error->all(FLERR, "Illegal compute capillary/munsat command: compute ID GROUP capillary/munsat");
  vector_flag = 1;
  size_vector = kSize;
  extvector = 0;
  vector = new double[kSize];
}

ComputeCapillaryMunsat::~ComputeCapillaryMunsat() { delete[] vector; }

void ComputeCapillaryMunsat::init()
{
  // capillary/munsat (alone or under hybrid/overlay) or a style with its bridges (gran/hooke/history/capillary/munsat)
  pair_ = dynamic_cast<PairCapillaryMunsat *>(force->pair_match("capillary/munsat", 0, 0));
  if (pair_ == nullptr)
    error->all(FLERR, "compute capillary/munsat requires pair_style capillary/munsat or gran/hooke/history/capillary/munsat");
}

void ComputeCapillaryMunsat::compute_vector()
{
  invoked_vector = update->ntimestep;
  // positions of the output step: fix deform's remap at the end of the step moved the owned atoms
  comm->forward_comm();
  const double uc = pair_->capillary_pressure(), gamma = pair_->surface_tension();
  double sum[kNSum] = {0.0};
  bool failed = false;
  pair_->for_each_bridge([&](int, int, const double *xi, const double *xj, double ri, double rj, double w) {
    const double l[3] = {xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]};
    const double d = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]), gap = d - ri - rj;
    const munsat_bridge *b = pair_->bridge_of(ri, rj);
    munsat_bridge_state s;
    if (munsat_bridge_properties(b, gap, &s) != MUNSAT_OK) {
      failed = true;
      return;
    }
    if (gap >= s.rupture_distance) return;    // breaks at the next force evaluation
    const double n[3] = {l[0] / d, l[1] / d, l[2] / d};
    const double lb = ri + rj + (gap > 0.0 ? gap : 0.0);
    sum[kCount] += w;
    sum[kWater] += w * s.volume;
    add_axial(sum + kEq5, n, -s.force * d, 0.0, w);
    add_axial(sum + kEq5b, n, -s.force * lb, 0.0, w);
    add_axial(sum + kEq4, n, -(uc * (s.mu_Vw[0] + s.mu_Ssw[0]) + gamma * (s.mu_Saw[0] + s.mu_Gamma[0])),
              -(uc * (s.mu_Vw[1] + s.mu_Ssw[1]) + gamma * (s.mu_Saw[1] + s.mu_Gamma[1])), w);
  });
  if (failed) error->one(FLERR, fmt::format("compute capillary/munsat: {}", munsat_last_error()));
  for (int i = 0; i < atom->nlocal; i++) sum[kSolid] += 4.0 / 3.0 * kPi * atom->radius[i] * atom->radius[i] * atom->radius[i];
  double all[kNSum];
  MPI_Allreduce(sum, all, kNSum, MPI_DOUBLE, MPI_SUM, world);
  const double V = domain->xprd * domain->yprd * domain->zprd, iv = 1.0 / V;
  vector[0] = all[kCount];
  vector[1] = all[kWater];
  vector[2] = V > all[kSolid] ? all[kWater] / (V - all[kSolid]) : 0.0;
  vector[3] = uc;
  for (int k = 0; k < 6; k++) {
    vector[4 + k] = iv * all[kEq5 + k];
    vector[10 + k] = iv * all[kEq5b + k];
    vector[16 + k] = iv * all[kEq4 + k];
  }
  double diff[6];
  for (int k = 0; k < 6; k++) diff[k] = vector[16 + k] - vector[10 + k];
  const double nb = frobenius(vector + 10);
  vector[22] = nb > 0 ? frobenius(diff) / nb : 0.0;
}
