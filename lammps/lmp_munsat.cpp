// lmp_munsat: LAMMPS (the system's liblammps) with pair_style capillary/munsat and compute
// capillary/munsat registered. Same command line as lmp: lmp_munsat -in INPUT [-var NAME VALUE]...
#include <mpi.h>

#include <cstdio>
#include <exception>

#include "input.h"
#include "lammps.h"
#include "register_styles.h"

int main(int argc, char **argv)
{
  MPI_Init(&argc, &argv);
  int status = 0;
  try {
    auto *lmp = new LAMMPS_NS::LAMMPS(argc, argv, MPI_COMM_WORLD);
    munsat_lammps::register_styles(lmp);
    lmp->input->file();
    delete lmp;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lmp_munsat: %s\n", e.what());
    status = 1;
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return status;
}
