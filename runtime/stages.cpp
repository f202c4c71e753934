// What each stage type does (runtime/stage_type.hpp): its start, the controller that sets the
// cell's velocity gradient L at every step, and the test that ends it; and the random packing of
// a generate stage.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/input_error.hpp"
#include "runtime/packing.hpp"
#include "runtime/runner.hpp"

namespace munsat::runtime {

namespace {
constexpr double kPi = 3.14159265358979323846;
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void Runner::generate(const StageSpec& s) {
  rng.seed(static_cast<std::uint64_t>(s.seed));
  const std::size_t n = static_cast<std::size_t>(sc.count);
  std::vector<double> r(n);
  double vs = 0.0;
  for (auto& x : r) {
    x = sc.radius_min + (sc.radius_max - sc.radius_min) * uniform01(rng);
    vs += 4.0 / 3.0 * kPi * x * x * x;
  }
  const double Lc = std::cbrt(vs / (1.0 - s.porosity));
  // progress lines (output.progress_interval) with an ETA: insertion from the spheres left at the
  // current rate, the quench from the trend of its convergence measure (runtime/stage_eta.hpp)
  const double t0 = wall_now();
  double last = t0;
  const bool show = !opt.quiet && sc.progress_interval > 0.0;
  std::vector<Vec3> xs;
  if (s.method == "quench") {
    ConvergenceEta eta;
    std::int64_t it_last = 0;
    const auto tick = [&](std::int64_t it, double c) {
      const double now = wall_now();
      if (!show || now - last < sc.progress_interval) return;
      const double ips = static_cast<double>(it - it_last) / (now - last);
      const double left = eta.steps_left(st.index, it, c);
      const std::string e = std::isfinite(left) && ips > 0
                                ? fmt::format("{:.0f} s (c = {:.3g}, falling)", left / ips, c)
                                : fmt::format("<= {:.0f} s (iteration limit; c = {:.3g}, not falling)",
                                              static_cast<double>(kQuenchMaxIterations - it) / std::max(ips, 1e-300), c);
      fmt::print("[{} generate] quench: iteration {}  c {:.3g}  {:.0f} iterations/s  ETA {}\n", s.file_index, it, c, ips, e);
      std::fflush(stdout);
      last = now;
      it_last = it;
    };
    QuenchResult g = quench_packing(std::move(r), Lc, rng, kQuenchMaxIterations, tick);
    if (!g.converged)
      throw InputError(s.key + ".porosity", fmt::format("{}", s.porosity),
                       fmt::format("too dense to remove every overlap of {} spheres in {} iterations (method quench; "
                                   "largest relative overlap left {:.3g}); use a larger porosity (random close packing is ~0.36)",
                                   n, g.iterations, g.max_overlap));
    if (!opt.quiet)
      fmt::print("stage {} generate: quench: {} iterations, {} list builds, {:.2f} s, every gap >= {:.3g} (r_i + r_j)\n",
                 s.file_index, g.iterations, g.builds, wall_now() - t0, -g.max_overlap);
    xs = std::move(g.x);
    r = std::move(g.r);
  } else {
    const auto tick = [&](std::size_t k) {
      const double now = wall_now();
      if (!show || now - last < sc.progress_interval) return;
      const double rate = static_cast<double>(k) / (now - t0);
      fmt::print("[{} generate] insert: {} of {} spheres  ETA {:.0f} s\n", s.file_index, k, n,
                 rate > 0 ? static_cast<double>(n - k) / rate : 0.0);
      std::fflush(stdout);
      last = now;
    };
    if (!insert_random(r, Lc, rng, 200000, xs, tick))
      throw InputError(s.key + ".porosity", fmt::format("{}", s.porosity),
                       fmt::format("too dense to insert {} random spheres without overlap; use a larger porosity "
                                   "(random insertion works up to a solid fraction of about 0.3; method quench "
                                   "reaches {})", n, kQuenchMinPorosity));
  }
  Particles& p = eng.edit_particles();
  p = Particles{};
  eng.pairs = Pairs{};
  eng.H = Lc * Mat3::Identity();
  eng.L.setZero();
  for (std::size_t k = 0; k < n; ++k) p.add(xs[k] / Lc, r[k], sc.density, static_cast<std::int64_t>(k));
  eng.need_build = true;
  eng.invalidate_kinematics();
  eng.update_dt();
}

void Runner::start_stage() {
  const StageSpec& s = sc.stages[st.index];
  st.started = true;
  st.stage_step = 0;
  st.eps.setZero();
  if (s.type == StageType::generate) {
    generate(s);
    if (!opt.quiet)
      fmt::print("stage {} generate: {} spheres, cell {:.4g} m, porosity {:.4f}, dt {:.4g} s\n", s.file_index,
                 eng.size(), eng.H(0, 0), eng.porosity(), eng.dt);
    return;
  }
  eng.set_friction_deg(s.type == StageType::compact ? s.friction_deg : sc.friction_deg);
  // the servo target: a stage's own p, else the last one held (a packing stays at its stress)
  const auto held_target = [&]() { return s.p_given ? s.p : (st.last_p_target > 0.0 ? st.last_p_target : s.p); };
  switch (s.type) {
    case StageType::compact:
      st.target_p = s.p;
      st.last_p_target = s.p;
      break;
    case StageType::stabilize:
      st.target_p = held_target();
      st.last_p_target = st.target_p;
      break;
    case StageType::triaxial: {
      const Mat3 S = eng.sums.total();
      st.lateral = std::isfinite(s.lateral_stress) ? s.lateral_stress
                   : (st.last_p_target > 0.0 ? st.last_p_target : 0.5 * (S(1, 1) + S(2, 2)));
      break;
    }
    case StageType::wet: {
      // impose u_c: bridges form at every contact in the next force pass (and at a distance with
      // form_distant); then the servo holds the TOTAL stress Sigma = sigma_cont + sigma_cap at p
      wet_->set_capillary_pressure(eng, s.u_c, s.key + ".u_c");
      std::int64_t formed = 0;
      if (s.form_distant) formed = wet_->form_distant(eng);
      st.target_p = held_target();
      st.last_p_target = st.target_p;
      if (!opt.quiet)
        fmt::print("stage {} wet: u_c = {:.6g} Pa, largest rupture distance {:.4g} m{}, total-stress target p = {:.6g} Pa\n",
                   s.file_index, s.u_c, wet_->max_rupture_gap_m(),
                   s.form_distant ? fmt::format(", {} bridges formed at a distance", formed) : std::string(), st.target_p);
      break;
    }
    case StageType::generate:
    case StageType::strain_path:
      break;
  }
  eng.par.damping = std::isfinite(s.damping) ? s.damping : sc.damping;
  if (!is_servo(s.type)) eng.L.setZero();
  eng.update_dt();
  stage_wall0_ = wall_now();
  stage_wall20_ = 0.0;  // set at this stage's 20th step (never, for a stage resumed after it)
  stage_step0_ = eng.step;
  if (!opt.quiet)
    fmt::print("stage {} {}: start at step {}, dt {:.4g} s\n", s.file_index, stage_name(s.type), eng.step, eng.dt);
}

bool Runner::strain_target_reached(const StageSpec& s) const {
  switch (s.type) {
    case StageType::strain_path: return eps_norm_of(st.eps) >= s.target;
    case StageType::triaxial: return st.eps[0] >= s.target_eps1;
    default: return false;
  }
}

bool Runner::stage_done(const StageSpec& s) {
  if (st.stage_step >= s.max_steps) {
    if (!opt.quiet) fmt::print("stage {} {}: max_steps = {} reached\n", s.file_index, stage_name(s.type), s.max_steps);
    return true;
  }
  if (holds_isotropic_stress(s.type)) {
    if (st.stage_step < 100) return false;
    if (!(eng.unbalanced < s.unbalanced_tol)) return false;
    const Mat3 S = eng.sums.total();  // Sigma (Eq. 2); sigma_cont when dry
    for (int k = 0; k < 3; ++k)
      if (std::abs(S(k, k) - st.target_p) > s.stress_tol * st.target_p) return false;
    return true;
  }
  if (s.type == StageType::strain_path || s.type == StageType::triaxial) return strain_target_reached(s);
  return true;
}

void Runner::servo_axis(int k, double target, const StageSpec& s) {
  const double err = target - eng.sums.total()(k, k);  // > 0: compress more (total stress when wet)
  const double K = eng.sums.stiff[k];
  double rate = 0.0;
  if (K > 0.0) rate = s.gain * err / K / eng.dt;
  else rate = err > 0 ? s.max_rate : -s.max_rate;
  rate = std::clamp(rate, -s.max_rate, s.max_rate);
  eng.L(k, k) = -rate;
}

void Runner::control(const StageSpec& s) {
  switch (s.type) {
    case StageType::compact:
    case StageType::stabilize:
    case StageType::wet:
      eng.L.setZero();
      for (int k = 0; k < 3; ++k) servo_axis(k, st.target_p, s);
      break;
    case StageType::strain_path: {  // Eq. 6
      eng.L.setZero();
      eng.L(0, 0) = -s.rate;
      const double lat = s.R > 0.0 ? s.rate / (2.0 * s.R) : 0.0;
      eng.L(1, 1) = lat;
      eng.L(2, 2) = lat;
      break;
    }
    case StageType::triaxial: {
      const double l11 = eng.L(1, 1), l22 = eng.L(2, 2);
      eng.L.setZero();
      eng.L(1, 1) = l11; eng.L(2, 2) = l22;
      eng.L(0, 0) = -s.rate;
      servo_axis(1, st.lateral, s);
      servo_axis(2, st.lateral, s);
      break;
    }
    case StageType::generate:
      break;
  }
}

}  // namespace munsat::runtime
