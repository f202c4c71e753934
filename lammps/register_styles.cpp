#include "register_styles.h"

#include "compute_capillary_munsat.h"
#include "force.h"
#include "lammps.h"
#include "modify.h"
#include "pair_capillary_munsat.h"

using namespace LAMMPS_NS;

namespace {
Pair *make_pair(LAMMPS *lmp) { return new PairCapillaryMunsat(lmp); }
Compute *make_compute(LAMMPS *lmp, int narg, char **arg) { return new ComputeCapillaryMunsat(lmp, narg, arg); }
}    // namespace

void munsat_lammps::register_styles(LAMMPS *lmp)
{
  (*lmp->force->pair_map)["capillary/munsat"] = &make_pair;
  (*lmp->modify->compute_map)["capillary/munsat"] = &make_compute;
}
