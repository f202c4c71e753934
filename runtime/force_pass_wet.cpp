// The force pass's kernels of the wet contact models (one per law combination of laws.hpp, with
// the capillary table).
#include "runtime/force_pass_kernel.hpp"

namespace munsat::runtime {

void ForcePass::run_wet(const ContactLaws& laws, const TableCapillary& capillary, bool want_sums, bool diag,
                        Particles& p, Pairs& pairs, const CellMotion& cell, KinematicsSnapshot& kin, Sums& sums,
                        double& unbalanced) {
  run_models(*this, laws, capillary, want_sums, diag, p, pairs, cell, kin, sums, unbalanced);
}

}  // namespace munsat::runtime
