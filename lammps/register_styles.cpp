#include "register_styles.h"

#include "compute_capillary_munsat.h"
#include "force.h"
#include "lammps.h"
#include "modify.h"
#include "pair_capillary_munsat.h"
#include "pair_gran_hooke_history_capillary_munsat.h"

using namespace LAMMPS_NS;

namespace {
Pair *make_pair(LAMMPS *lmp) { return new PairCapillaryMunsat(lmp); }
Pair *make_pair_hooke(LAMMPS *lmp) { return new PairGranHookeHistoryCapillaryMunsat(lmp); }
Compute *make_compute(LAMMPS *lmp, int narg, char **arg) { return new ComputeCapillaryMunsat(lmp, narg, arg); }
}    // namespace

void munsat_lammps::register_styles(LAMMPS *lmp)
{
  (*lmp->force->pair_map)["capillary/munsat"] = &make_pair;
  (*lmp->force->pair_map)["gran/hooke/history/capillary/munsat"] = &make_pair_hooke;
  (*lmp->modify->compute_map)["capillary/munsat"] = &make_compute;
}
