#include "runtime/health_check.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/exit_status.hpp"

namespace munsat::runtime {
namespace {

std::string cause(const Engine& e) {
  const double crit = e.critical_dt();
  const double ratio = crit > 0.0 ? e.dt / crit : 0.0;
  if (e.par.dt_fixed > 0.0)
    return fmt::format("likely cause: the time step integrator.dt = {:.4g} s is {:.3g} times the critical time step "
                       "{:.4g} s (sqrt(m_min/k_max)); remove integrator.dt (automatic step: integrator.dt_fraction x "
                       "critical) or lower it",
                       e.dt, ratio, crit);
  return fmt::format("likely cause: the time step dt = {:.4g} s ({:.3g} x the critical {:.4g} s, "
                     "integrator.dt_fraction) is too large for the forces of this scene (lower integrator.dt_fraction, "
                     "or check material.young and the stage's rates)",
                     e.dt, ratio, crit);
}

// The first particle whose state is not finite, or the one that moved most; its description.
std::string culprit(const Engine& e) {
  const std::size_t n = e.size();
  const Particles& p = e.particles();
  auto finite3 = [&](const std::array<std::vector<double>, 3>& a, std::size_t k) {
    return std::isfinite(a[0][k]) && std::isfinite(a[1][k]) && std::isfinite(a[2][k]);
  };
  for (std::size_t k = 0; k < n; ++k) {
    const char* what = !finite3(p.f, k) ? "force" : !finite3(p.v, k) ? "velocity" : !finite3(p.s, k) ? "position" : nullptr;
    if (what) return fmt::format("particle {} (id {}) has a non-finite {}", k, p.id[k], what);
  }
  std::size_t worst = 0;
  double d2max = -1.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 ds(p.s[0][k] - p.sref[0][k], p.s[1][k] - p.sref[1][k], p.s[2][k] - p.sref[2][k]);
    const double d2 = (e.H * ds).squaredNorm();
    if (d2 > d2max) { d2max = d2; worst = k; }
  }
  return fmt::format("particle {} (id {}, radius {:.4g} m) moved {:.4g} m since the last neighbour-list build", worst,
                     n ? p.id[worst] : 0, n ? p.r[worst] : 0.0, std::sqrt(std::max(d2max, 0.0)));
}

[[noreturn]] void fail(const Engine& e, const std::string& what) {
  throw RunFailure(fmt::format("health check: the run blew up at step {}: {}; {}. The run stopped; the last "
                               "checkpoint written before is kept.",
                               e.step, what, cause(e)));
}

}  // namespace

std::string check_time_step(const Engine& e, double fixed_dt) {
  if (!(fixed_dt > 0.0)) return "";
  const double crit = e.critical_dt();
  if (!(crit > 0.0) || fixed_dt <= crit) return "";
  return fmt::format("warning: integrator.dt = {:.4g} s is {:.3g} times the critical time step {:.4g} s "
                     "(sqrt(m_min/k_max); the automatic step is integrator.dt_fraction x critical){}",
                     fixed_dt, fixed_dt / crit, crit,
                     fixed_dt > 2.0 * crit ? ": above the integrator's stability limit (2x), the run will blow up"
                                           : ": contacts are resolved in fewer than 3 steps");
}

void check_health(const Engine& e, bool sums_fresh) {
  const double bound = e.list_skin + 0.5 * e.list_r_min;  // both cached at the last list build
  if (!(e.max_disp <= bound)) {
    if (!std::isfinite(e.max_disp)) fail(e, culprit(e));
    fail(e, culprit(e) + fmt::format(", more than skin + r_min/2 = {:.4g} m (contacts are no longer resolved)", bound));
  }
  if (!e.H.allFinite()) fail(e, "the cell matrix is not finite");
  if (!(e.H.determinant() > 0.0))
    fail(e, fmt::format("the cell turned inside out (det H = {:.4g} m^3): the strain increment of this step, ||L|| dt "
                        "= {:.3g}, is not small",
                        e.H.determinant(), e.L.norm() * e.dt));
  if (sums_fresh && !(e.sums.total().allFinite() && std::isfinite(e.unbalanced)))
    fail(e, "the stress is not finite (" + culprit(e) + ")");
}

}  // namespace munsat::runtime
