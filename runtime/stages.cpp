// What each stage type does (runtime/stage_type.hpp): its start, the controller that sets the
// cell's velocity gradient L at every step, and the test that ends it; and the random packing of
// a generate stage.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/input_error.hpp"
#include "runtime/runner.hpp"

namespace munsat::runtime {

namespace {
constexpr double kPi = 3.14159265358979323846;
double u01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void Runner::generate(const StageSpec& s) {
  rng.seed(static_cast<std::uint64_t>(s.seed));
  const std::size_t n = static_cast<std::size_t>(sc.count);
  std::vector<double> r(n);
  double vs = 0.0, rmax = 0.0;
  for (auto& x : r) {
    x = sc.radius_min + (sc.radius_max - sc.radius_min) * u01(rng);
    vs += 4.0 / 3.0 * kPi * x * x * x;
    rmax = std::max(rmax, x);
  }
  const double Lc = std::cbrt(vs / (1.0 - s.porosity));
  const int nb = std::max(1, static_cast<int>(std::floor(Lc / (2.0 * rmax))));
  std::vector<std::vector<std::int32_t>> grid(static_cast<std::size_t>(nb) * nb * nb);
  std::vector<Vec3> xs;
  xs.reserve(n);
  auto bidx = [&](int a, int b, int c) { return (static_cast<std::size_t>(a) * nb + b) * nb + c; };
  for (std::size_t k = 0; k < n; ++k) {
    bool placed = false;
    for (int attempt = 0; attempt < 200000 && !placed; ++attempt) {
      Vec3 x(Lc * u01(rng), Lc * u01(rng), Lc * u01(rng));
      int b[3];
      for (int d = 0; d < 3; ++d) b[d] = std::min(nb - 1, static_cast<int>(x[d] / Lc * nb));
      bool ok = true;
      const int lo = nb < 3 ? 0 : -1, hi = nb < 3 ? nb - 1 : 1;
      for (int dx = lo; dx <= hi && ok; ++dx)
        for (int dy = lo; dy <= hi && ok; ++dy)
          for (int dz = lo; dz <= hi && ok; ++dz) {
            const int cx = nb < 3 ? dx : (b[0] + dx + nb) % nb, cy = nb < 3 ? dy : (b[1] + dy + nb) % nb,
                      cz = nb < 3 ? dz : (b[2] + dz + nb) % nb;
            for (std::int32_t o : grid[bidx(cx, cy, cz)]) {
              Vec3 d = xs[o] - x;
              for (int c = 0; c < 3; ++c) d[c] -= Lc * std::round(d[c] / Lc);
              const double rs = r[k] + r[o];
              if (d.squaredNorm() < rs * rs) { ok = false; break; }
            }
          }
      if (ok) {
        grid[bidx(b[0], b[1], b[2])].push_back(static_cast<std::int32_t>(k));
        xs.push_back(x);
        placed = true;
      }
    }
    if (!placed)
      throw InputError(s.key + ".porosity", fmt::format("{}", s.porosity),
                       fmt::format("too dense to insert {} random spheres without overlap; use a larger porosity "
                                   "(random insertion works up to a solid fraction of about 0.3)", n));
  }
  eng.p = Particles{};
  eng.pairs = Pairs{};
  eng.H = Lc * Mat3::Identity();
  eng.L.setZero();
  for (std::size_t k = 0; k < n; ++k) eng.p.add(xs[k] / Lc, r[k], sc.density, static_cast<std::int64_t>(k));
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
                 eng.p.size(), eng.H(0, 0), eng.porosity(), eng.dt);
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
