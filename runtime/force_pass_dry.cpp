// The force pass's kernels of the dry contact models (one per law combination of laws.hpp).
#include "runtime/force_pass_kernel.hpp"

namespace munsat::runtime {

void ForcePass::run_dry(const ContactLaws& laws, bool want_sums, bool diag, Particles& p, Pairs& pairs,
                        const CellMotion& cell, KinematicsSnapshot& kin, Sums& sums, double& unbalanced) {
  run_models(*this, laws, NoCapillary{}, want_sums, diag, p, pairs, cell, kin, sums, unbalanced);
}

}  // namespace munsat::runtime
