// Registers pair_style capillary/munsat and compute capillary/munsat in a LAMMPS instance, as
// the PLUGIN package does: by inserting their factories into the style maps.
#ifndef MUNSAT_LAMMPS_REGISTER_STYLES_H
#define MUNSAT_LAMMPS_REGISTER_STYLES_H

namespace LAMMPS_NS {
class LAMMPS;
}

namespace munsat_lammps {
void register_styles(LAMMPS_NS::LAMMPS *lmp);
}

#endif
