// The LAMMPS plugin (for LAMMPS builds with the PLUGIN package): `plugin load munsatplugin.so`
// registers pair_style capillary/munsat, pair_style gran/hooke/history/capillary/munsat and
// compute capillary/munsat.
#include "compute_capillary_munsat.h"
#include "lammpsplugin.h"
#include "pair_capillary_munsat.h"
#include "pair_gran_hooke_history_capillary_munsat.h"
#include "version.h"

using namespace LAMMPS_NS;

namespace {
void *make_pair(void *lmp) { return new PairCapillaryMunsat(static_cast<LAMMPS *>(lmp)); }
void *make_pair_hooke(void *lmp) { return new PairGranHookeHistoryCapillaryMunsat(static_cast<LAMMPS *>(lmp)); }
void *make_compute(void *lmp, int narg, char **arg)
{
  return new ComputeCapillaryMunsat(static_cast<LAMMPS *>(lmp), narg, arg);
}
}    // namespace

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto reg = reinterpret_cast<lammpsplugin_regfunc>(regfunc);
  lammpsplugin_t plugin;
  plugin.version = LAMMPS_VERSION;
  plugin.style = "pair";
  plugin.name = "capillary/munsat";
  plugin.info = "munsat liquid-bridge forces from a Laplace-Young table";
  plugin.author = "munsat";
  plugin.creator.v1 = &make_pair;
  plugin.handle = handle;
  reg(&plugin, lmp);
  plugin.name = "gran/hooke/history/capillary/munsat";
  plugin.info = "gran/hooke/history contacts and munsat liquid bridges in one pass";
  plugin.creator.v1 = &make_pair_hooke;
  reg(&plugin, lmp);
  plugin.style = "compute";
  plugin.name = "capillary/munsat";
  plugin.info = "munsat capillary stresses (Eqs. 4, 5), S_r, bridge count";
  plugin.creator.v2 = &make_compute;
  reg(&plugin, lmp);
}
