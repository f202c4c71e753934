#include "runtime/runner.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/input_error.hpp"

namespace munsat::runtime {

namespace {
constexpr double kPi = 3.14159265358979323846;
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double u01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
bool is_servo(const StageSpec& s) {
  return s.type == "compact" || s.type == "stabilize" || s.type == "triaxial" || s.type == "wet";
}

// --- binary checkpoint helpers -------------------------------------------------------------
constexpr char kMagic[8] = {'M', 'U', 'N', 'S', 'A', 'T', 'C', 'P'};
constexpr std::uint32_t kVersion = 1;

struct BinOut {
  std::ofstream o;
  template <class T> void pod(const T& x) { o.write(reinterpret_cast<const char*>(&x), sizeof(T)); }
  template <class T> void vec(const std::vector<T>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    o.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  void mat(const Mat3& m) { for (int k = 0; k < 9; ++k) pod(m.data()[k]); }
};
struct BinIn {
  std::ifstream i;
  std::string path;
  void fail(const std::string& where) const { throw FileFormatError(path, where, "truncated or corrupt checkpoint"); }
  template <class T> void pod(T& x) {
    i.read(reinterpret_cast<char*>(&x), sizeof(T));
    if (!i) fail("field");
  }
  template <class T> void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (n > (1ull << 36)) fail("array size");
    v.resize(n);
    i.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!i) fail("array");
  }
  void str(std::string& s) {
    std::uint64_t n = 0;
    pod(n);
    if (n > (1ull << 32)) fail("string size");
    s.resize(n);
    i.read(s.data(), static_cast<std::streamsize>(n));
    if (!i) fail("string");
  }
  void mat(Mat3& m) { for (int k = 0; k < 9; ++k) pod(m.data()[k]); }
};
}  // namespace

std::string path_join(const std::string& dir, const std::string& file) {
  if (file.empty()) return file;
  if (file[0] == '/' || dir.empty() || dir == ".") return file;
  return (std::filesystem::path(dir) / file).string();
}

Runner::Runner(Scene scene, RunOptions o) : sc(std::move(scene)), opt(std::move(o)) {
  EngineParams ep;
  ep.density = sc.density;
  ep.young = sc.young;
  ep.stiffness_ratio = sc.stiffness_ratio;
  ep.tan_phi = std::tan(sc.friction_deg * kPi / 180.0);
  ep.damping = sc.damping;
  ep.dt_fraction = sc.dt_fraction;
  ep.dt_fixed = sc.dt;
  ep.skin_factor = sc.skin_factor;
  ep.gap = sc.interaction_gap;
  eng.set_params(ep);
  if (!sc.positions.empty()) init_particles();
  if (sc.wet()) init_wet();
}

// Wet scenes (issue 5): the table is loaded here, before any stage runs, so that a bad table,
// contact angle, radius range or u_c is reported at once; every wet stage's u_c is checked.
// The engine switches to the wet kernel when the first wet stage starts. Dry scenes never get here.
void Runner::init_wet() {
  double rmin = sc.radius_min, rmax = sc.radius_max;
  if (!sc.positions.empty()) {
    rmin = rmax = sc.positions[0][3];
    for (const auto& P : sc.positions) { rmin = std::min(rmin, P[3]); rmax = std::max(rmax, P[3]); }
  }
  std::vector<std::size_t> wet_stages;
  for (std::size_t k = 0; k < sc.stages.size(); ++k)
    if (sc.stages[k].type == "wet") wet_stages.push_back(k);
  auto key = [this](std::size_t k) { return sc.stages[k].key + ".u_c"; };
  const std::size_t k0 = wet_stages.front();
  wet_ = std::make_unique<WetCoupling>(sc.table, sc.surface_tension, sc.contact_angle, rmin, rmax, sc.stages[k0].u_c,
                                       key(k0));
  Engine probe;  // checks the other wet stages' u_c against the table without touching eng
  for (std::size_t k : wet_stages)
    if (k != k0) wet_->set_capillary_pressure(probe, sc.stages[k].u_c, key(k));
  if (wet_stages.size() > 1) wet_->set_capillary_pressure(probe, sc.stages[k0].u_c, key(k0));
}

void Runner::init_particles() {
  eng.H = Mat3::Zero();
  for (int d = 0; d < 3; ++d) eng.H(d, d) = sc.cell_size[d];
  if (!sc.file.empty())
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) eng.H(a, b) = sc.cell_matrix[3 * a + b];
  const Mat3 Hi = eng.H.inverse();
  for (std::size_t k = 0; k < sc.positions.size(); ++k) {
    const auto& P = sc.positions[k];
    const Vec3 s = Hi * Vec3(P[0], P[1], P[2]);
    eng.p.add(s, P[3], sc.density, static_cast<std::int64_t>(k));
  }
  eng.need_build = true;
  eng.invalidate_kinematics();
  eng.update_dt();
}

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
  if (s.type == "generate") {
    generate(s);
    if (!opt.quiet)
      fmt::print("stage {} generate: {} spheres, cell {:.4g} m, porosity {:.4f}, dt {:.4g} s\n", s.file_index,
                 eng.p.size(), eng.H(0, 0), eng.porosity(), eng.dt);
    return;
  }
  double p_now = 0.0, q_now = 0.0;
  p_q(eng.sums.sigma, p_now, q_now);
  if (s.type == "compact") {
    eng.set_friction_deg(s.friction_deg);
    st.target_p = s.p;
    st.last_p_target = s.p;
  } else {
    eng.set_friction_deg(sc.friction_deg);
  }
  if (s.type == "stabilize") {
    st.target_p = s.p_given ? s.p : (st.last_p_target > 0.0 ? st.last_p_target : s.p);
    st.last_p_target = st.target_p;
  }
  if (s.type == "triaxial") {
    const Mat3 S = eng.sums.total();
    st.lateral = std::isfinite(s.lateral_stress) ? s.lateral_stress
                 : (st.last_p_target > 0.0 ? st.last_p_target : 0.5 * (S(1, 1) + S(2, 2)));
  }
  if (s.type == "wet") {
    // impose u_c: bridges form at every contact in the next force pass (and at a distance with
    // form_distant); then the servo holds the TOTAL stress Sigma = sigma_cont + sigma_cap at p
    wet_->set_capillary_pressure(eng, s.u_c, s.key + ".u_c");
    std::int64_t formed = 0;
    if (s.form_distant) formed = wet_->form_distant(eng);
    st.target_p = s.p_given ? s.p : (st.last_p_target > 0.0 ? st.last_p_target : s.p);
    st.last_p_target = st.target_p;
    if (!opt.quiet)
      fmt::print("stage {} wet: u_c = {:.6g} Pa, largest rupture distance {:.4g} m{}, total-stress target p = {:.6g} Pa\n",
                 s.file_index, s.u_c, wet_->max_rupture_gap_m(),
                 s.form_distant ? fmt::format(", {} bridges formed at a distance", formed) : std::string(), st.target_p);
  }
  eng.par.damping = std::isfinite(s.damping) ? s.damping : sc.damping;
  if (!is_servo(s)) eng.L.setZero();
  eng.update_dt();
  stage_wall0_ = wall_now();
  stage_step0_ = eng.step;
  if (!opt.quiet) fmt::print("stage {} {}: start at step {}, dt {:.4g} s\n", s.file_index, s.type, eng.step, eng.dt);
}

static double eps_norm_of(const Vec3& e) {
  const double e3 = 0.5 * (e[1] + e[2]);
  return std::sqrt(e[0] * e[0] + 2.0 * e3 * e3);
}

bool Runner::stage_done(const StageSpec& s) {
  if (st.stage_step >= s.max_steps) {
    if (!opt.quiet) fmt::print("stage {} {}: max_steps = {} reached\n", s.file_index, s.type, s.max_steps);
    return true;
  }
  if (s.type == "compact" || s.type == "stabilize" || s.type == "wet") {
    if (st.stage_step < 100) return false;
    if (!(eng.unbalanced < s.unbalanced_tol)) return false;
    const Mat3 S = eng.sums.total();  // Sigma (Eq. 2); sigma_cont when dry
    for (int k = 0; k < 3; ++k)
      if (std::abs(S(k, k) - st.target_p) > s.stress_tol * st.target_p) return false;
    return true;
  }
  if (s.type == "strain_path") return eps_norm_of(st.eps) >= s.target;
  if (s.type == "triaxial") return st.eps[0] >= s.target_eps1;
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
  if (s.type == "compact" || s.type == "stabilize" || s.type == "wet") {
    eng.L.setZero();
    for (int k = 0; k < 3; ++k) servo_axis(k, st.target_p, s);
  } else if (s.type == "strain_path") {
    eng.L.setZero();
    eng.L(0, 0) = -s.rate;
    const double lat = s.R > 0.0 ? s.rate / (2.0 * s.R) : 0.0;
    eng.L(1, 1) = lat;
    eng.L(2, 2) = lat;
  } else if (s.type == "triaxial") {
    const double l11 = eng.L(1, 1), l22 = eng.L(2, 2);
    eng.L.setZero();
    eng.L(1, 1) = l11; eng.L(2, 2) = l22;
    eng.L(0, 0) = -s.rate;
    servo_axis(1, st.lateral, s);
    servo_axis(2, st.lateral, s);
  }
}

Measure Runner::measure() {
  Measure m;
  m.step = eng.step;
  m.time = eng.time;
  m.stage = st.index < static_cast<int>(sc.stages.size()) ? sc.stages[st.index].file_index : st.index;
  m.stage_type = st.index < static_cast<int>(sc.stages.size()) ? sc.stages[st.index].type : "end";
  m.eps = st.eps;
  m.eps_norm = eps_norm_of(st.eps);
  m.eps_v = st.eps.sum();
  m.sigma = eng.sums.sigma;
  m.sigma_n = eng.sums.sigma_n;
  m.sigma_t = eng.sums.sigma_t;
  p_q(m.sigma, m.p, m.q);
  p_q(m.sigma_n, m.p_n, m.q_n);
  p_q(m.sigma_t, m.p_t, m.q_t);
  m.porosity = eng.porosity();
  m.volume = eng.volume();
  eng.coordination(m.z, m.z_mech, m.n_contacts, m.n_rattlers);
  m.unbalanced = eng.unbalanced;
  m.kinetic = eng.kinetic_energy();
  m.dt = eng.dt;
  if (wet_) {
    m.wet = true;
    if (eng.wet) m.w = wet_->measure(eng);
    else m.w.sigma_total = m.sigma;
  }
  return m;
}

namespace {
const std::vector<std::string>& h5_columns() {
  static const std::vector<std::string> c = {
      "step", "time_s", "stage", "eps1", "eps2", "eps3", "eps_norm", "eps_v", "p_cont_Pa", "q_cont_Pa",
      "p_cont_normal_Pa", "q_cont_normal_Pa", "p_cont_shear_Pa", "q_cont_shear_Pa", "s11_Pa", "s12_Pa", "s13_Pa",
      "s21_Pa", "s22_Pa", "s23_Pa", "s31_Pa", "s32_Pa", "s33_Pa", "porosity", "volume_m3", "coordination",
      "coordination_mech", "n_contacts", "n_rattlers", "unbalanced", "kinetic_J", "dt_s"};
  return c;
}

// Capillary columns of a wet scene (issue 5; runtime/README.md): names and values in one place.
const char* const kT[9] = {"11", "12", "13", "21", "22", "23", "31", "32", "33"};
std::vector<std::string> wet_columns() {
  std::vector<std::string> c = {"u_c_Pa", "n_bridges", "S_r", "water_content", "water_volume_m3",
                                "p_cap_Pa", "q_cap_Pa", "p_cap_eq4_Pa", "q_cap_eq4_Pa", "p_cap_eq5_bridge_Pa",
                                "q_cap_eq5_bridge_Pa", "rel_eq4_eq5", "rel_eq4closed_eq5", "eq4_eq5_flag",
                                "rel_overlap", "p_Vw_Pa", "q_Vw_Pa", "p_Ssw_Pa", "q_Ssw_Pa", "p_Saw_Pa", "q_Saw_Pa",
                                "p_Gamma_Pa", "q_Gamma_Pa", "p_total_Pa", "q_total_Pa", "p_bishop_Pa", "q_bishop_Pa"};
  for (const char* t : {"cap", "cap_eq4", "total", "Vw", "Ssw", "Saw", "Gamma"})
    for (const char* ab : kT) c.push_back(fmt::format("{}{}_Pa", t, ab));
  return c;
}
std::vector<double> wet_values(const Measure& m) {
  const WetMeasure& w = m.w;
  auto pq = [](const Mat3& s) { double p = 0, q = 0; p_q(s, p, q); return std::array<double, 2>{p, q}; };
  const auto c5 = pq(w.sigma_cap), c4 = pq(w.sigma_cap_eq4), cb = pq(w.sigma_cap_bridge), vw = pq(w.c_Vw),
             ss = pq(w.c_Ssw), sa = pq(w.c_Saw), ga = pq(w.c_Gamma), to = pq(w.sigma_total), bi = pq(w.bishop);
  std::vector<double> v = {w.u_c, static_cast<double>(w.n_bridges), w.S_r, w.water_content, w.water_volume,
                           c5[0], c5[1], c4[0], c4[1], cb[0], cb[1], w.rel_eq4_eq5, w.rel_eq4c_eq5,
                           w.check_flag ? 1.0 : 0.0, w.rel_overlap, vw[0], vw[1], ss[0], ss[1], sa[0], sa[1],
                           ga[0], ga[1], to[0], to[1], bi[0], bi[1]};
  for (const Mat3* t : {&w.sigma_cap, &w.sigma_cap_eq4, &w.sigma_total, &w.c_Vw, &w.c_Ssw, &w.c_Saw, &w.c_Gamma})
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) v.push_back((*t)(a, b));
  return v;
}
}  // namespace

void Runner::write_row(const Measure& m) {
  if (h5_) {
    std::vector<double> v = {static_cast<double>(m.step), m.time, static_cast<double>(m.stage), m.eps[0], m.eps[1],
                             m.eps[2], m.eps_norm, m.eps_v, m.p, m.q, m.p_n, m.q_n, m.p_t, m.q_t};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) v.push_back(m.sigma(a, b));
    for (double x : {m.porosity, m.volume, m.z, m.z_mech, static_cast<double>(m.n_contacts),
                     static_cast<double>(m.n_rattlers), m.unbalanced, m.kinetic, m.dt})
      v.push_back(x);
    if (m.wet)
      for (double x : wet_values(m)) v.push_back(x);
    h5_->append_row(v);
  }
  if (!csv_) return;
  if (csv_header_needed_) {
    *csv_ << "step,time_s,stage,stage_type,eps1,eps2,eps3,eps_norm,eps_v,p_cont_Pa,q_cont_Pa,"
             "p_cont_normal_Pa,q_cont_normal_Pa,p_cont_shear_Pa,q_cont_shear_Pa,"
             "s11_Pa,s12_Pa,s13_Pa,s21_Pa,s22_Pa,s23_Pa,s31_Pa,s32_Pa,s33_Pa,"
             "porosity,volume_m3,coordination,coordination_mech,n_contacts,n_rattlers,"
             "unbalanced,kinetic_J,dt_s";
    if (m.wet)
      for (const auto& c : wet_columns()) *csv_ << "," << c;
    *csv_ << "\n";
    csv_header_needed_ = false;
  }
  std::string row = fmt::format("{},{:.10g},{},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}",
                                m.step, m.time, m.stage, m.stage_type, m.eps[0], m.eps[1], m.eps[2], m.eps_norm, m.eps_v,
                                m.p, m.q, m.p_n, m.q_n, m.p_t, m.q_t);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) row += fmt::format(",{:.10g}", m.sigma(a, b));
  row += fmt::format(",{:.10g},{:.10g},{:.10g},{:.10g},{},{},{:.10g},{:.10g},{:.10g}", m.porosity, m.volume, m.z,
                     m.z_mech, m.n_contacts, m.n_rattlers, m.unbalanced, m.kinetic, m.dt);
  if (m.wet)
    for (double x : wet_values(m)) row += fmt::format(",{:.12g}", x);
  row += "\n";
  if (m.wet && m.w.check_flag && !opt.quiet)
    fmt::print("WARNING: step {}: Eq. 4 and Eq. 5 differ by {:.3g} (relative) > {:.1g}, above the lookup's error bound\n",
               m.step, m.w.rel_eq4_eq5, WetCoupling::check_tolerance);
  *csv_ << row;
  csv_->flush();
}

void Runner::progress(const StageSpec& s, bool force) {
  if (opt.quiet || sc.progress_interval <= 0.0) return;
  const double now = wall_now();
  if (!force && now - last_progress_ < sc.progress_interval) return;
  const double el = now - last_progress_;
  const double sps = el > 0 ? static_cast<double>(eng.step - step_at_progress_) / el : 0.0;
  last_progress_ = now;
  step_at_progress_ = eng.step;
  double p = 0, q = 0;
  const Mat3 S = eng.sums.total();  // total stress when wet
  p_q(S, p, q);
  std::string what, eta = "-";
  if (is_servo(s) && s.type != "triaxial") {
    double err = 0.0;
    for (int k = 0; k < 3; ++k) err = std::max(err, std::abs(S(k, k) - st.target_p) / st.target_p);
    what = fmt::format("p {:.3f} kPa  stress err {:.2e}  unbal {:.2e}  porosity {:.4f}", p / 1e3, err, eng.unbalanced,
                       eng.porosity());
  } else {
    const double cur = s.type == "strain_path" ? eps_norm_of(st.eps) : st.eps[0];
    const double tgt = s.type == "strain_path" ? s.target : s.target_eps1;
    const double per_step = s.rate * eng.dt * (s.type == "strain_path" ? eps_norm_of(Vec3(1.0, s.R > 0 ? -0.5 / s.R : 0.0, s.R > 0 ? -0.5 / s.R : 0.0)) : 1.0);
    if (sps > 0 && per_step > 0) eta = fmt::format("{:.0f} s", (tgt - cur) / per_step / sps);
    what = fmt::format("strain {:.3e}/{:.3e}  p {:.3f} kPa  q {:.3f} kPa", cur, tgt, p / 1e3, q / 1e3);
  }
  fmt::print("[{} {}] step {}  {}  {:.0f} steps/s  ETA {}\n", s.file_index, s.type, eng.step, what, sps, eta);
  std::fflush(stdout);
}

std::string Runner::checkpoint_path() const {
  if (!opt.checkpoint_override.empty()) return opt.checkpoint_override;
  if (sc.checkpoint.empty()) return "";
  return path_join(sc.out_dir, sc.checkpoint);
}

void Runner::write_checkpoint(const std::string& path) const {
  if (path.empty()) return;
  const std::string tmp = path + ".tmp";
  {
    BinOut b;
    b.o.open(tmp, std::ios::binary | std::ios::trunc);
    if (!b.o) throw InputError("output.checkpoint", path, "a writable path");
    b.o.write(kMagic, 8);
    b.pod(kVersion);
    b.str(sc.text);
    const auto& P = eng.p;
    for (int d = 0; d < 3; ++d) { b.vec(P.s[d]); b.vec(P.v[d]); b.vec(P.w[d]); b.vec(P.sref[d]); }
    for (int d = 0; d < 4; ++d) b.vec(P.q[d]);
    b.vec(P.r); b.vec(P.m); b.vec(P.inv_m); b.vec(P.inv_I); b.vec(P.id);
    const auto& Q = eng.pairs;
    b.vec(Q.i); b.vec(Q.j); b.vec(Q.kn);
    for (int d = 0; d < 3; ++d) { b.vec(Q.shift[d]); b.vec(Q.fs[d]); b.vec(Q.nprev[d]); }
    b.vec(Q.touching); b.vec(Q.bridge); b.vec(Q.off); b.vec(Q.ent);
    b.mat(eng.H); b.mat(eng.L); b.mat(eng.Href);
    b.pod(eng.dt); b.pod(eng.time); b.pod(eng.step); b.pod(eng.n_rebuilds);
    b.pod(static_cast<std::uint8_t>(eng.need_build));
    b.pod(eng.max_disp); b.pod(eng.unbalanced); b.pod(eng.par.tan_phi);
    b.pod(eng.rmax_cache_); b.pod(eng.skin_cache_);
    b.mat(eng.sums.sigma); b.mat(eng.sums.sigma_n); b.mat(eng.sums.sigma_t);
    for (int k = 0; k < 3; ++k) b.pod(eng.sums.stiff[k]);
    b.pod(eng.sums.sum_fc); b.pod(eng.sums.n_contacts);
    b.pod(st.index); b.pod(static_cast<std::uint8_t>(st.started)); b.pod(st.stage_step);
    for (int k = 0; k < 3; ++k) b.pod(st.eps[k]);
    b.pod(st.target_p); b.pod(st.lateral); b.pod(st.last_p_target);
    b.pod(static_cast<std::uint8_t>(st.finished_all));
    std::ostringstream rs;
    rs << rng;
    b.str(rs.str());
    b.pod(vtk_frame);
    b.vec(frame_times);
    b.o.write(kMagic, 8);
    b.o.flush();
    if (!b.o) throw InputError("output.checkpoint", path, "a writable path (write failed)");
  }
  std::filesystem::rename(tmp, path);
}

void Runner::read_checkpoint(const std::string& path) {
  BinIn b;
  b.path = path;
  b.i.open(path, std::ios::binary);
  if (!b.i) throw InputError("--resume", path, "a readable checkpoint file");
  char mg[8];
  b.i.read(mg, 8);
  if (!b.i || std::string(mg, 8) != std::string(kMagic, 8)) throw FileFormatError(path, "header", "not a munsat-run checkpoint");
  std::uint32_t ver = 0;
  b.pod(ver);
  if (ver != kVersion) throw FileFormatError(path, "version", "unsupported checkpoint version " + std::to_string(ver));
  std::string text;
  b.str(text);
  auto& P = eng.p;
  for (int d = 0; d < 3; ++d) { b.vec(P.s[d]); b.vec(P.v[d]); b.vec(P.w[d]); b.vec(P.sref[d]); }
  for (int d = 0; d < 4; ++d) b.vec(P.q[d]);
  b.vec(P.r); b.vec(P.m); b.vec(P.inv_m); b.vec(P.inv_I); b.vec(P.id);
  const std::size_t n = P.r.size();
  for (int d = 0; d < 3; ++d) { P.f[d].assign(n, 0.0); P.t[d].assign(n, 0.0); }
  auto& Q = eng.pairs;
  b.vec(Q.i); b.vec(Q.j); b.vec(Q.kn);
  for (int d = 0; d < 3; ++d) { b.vec(Q.shift[d]); b.vec(Q.fs[d]); b.vec(Q.nprev[d]); }
  b.vec(Q.touching); b.vec(Q.bridge); b.vec(Q.off); b.vec(Q.ent);
  const std::size_t np = Q.i.size();
  Q.out.assign(np, Pairs::Out{});
  eng.index_pairs();
  eng.invalidate_kinematics();
  b.mat(eng.H); b.mat(eng.L); b.mat(eng.Href);
  std::uint8_t u8 = 0;
  b.pod(eng.dt); b.pod(eng.time); b.pod(eng.step); b.pod(eng.n_rebuilds);
  b.pod(u8); eng.need_build = u8 != 0;
  b.pod(eng.max_disp); b.pod(eng.unbalanced); b.pod(eng.par.tan_phi);
  eng.model.tangential.tan_phi = eng.par.tan_phi;
  b.pod(eng.rmax_cache_); b.pod(eng.skin_cache_);
  b.mat(eng.sums.sigma); b.mat(eng.sums.sigma_n); b.mat(eng.sums.sigma_t);
  for (int k = 0; k < 3; ++k) b.pod(eng.sums.stiff[k]);
  b.pod(eng.sums.sum_fc); b.pod(eng.sums.n_contacts);
  b.pod(st.index); b.pod(u8); st.started = u8 != 0; b.pod(st.stage_step);
  for (int k = 0; k < 3; ++k) b.pod(st.eps[k]);
  b.pod(st.target_p); b.pod(st.lateral); b.pod(st.last_p_target);
  b.pod(u8); st.finished_all = u8 != 0;
  std::string rs;
  b.str(rs);
  std::istringstream ri(rs);
  ri >> rng;
  b.pod(vtk_frame);
  b.vec(frame_times);
  b.i.read(mg, 8);
  if (!b.i || std::string(mg, 8) != std::string(kMagic, 8)) throw FileFormatError(path, "trailer", "truncated checkpoint");
}

std::unique_ptr<Runner> Runner::from_checkpoint(const std::string& path, const std::vector<std::string>& overrides,
                                                RunOptions o) {
  std::string text;
  {
    BinIn b;
    b.path = path;
    b.i.open(path, std::ios::binary);
    if (!b.i) throw InputError("--resume", path, "a readable checkpoint file");
    char mg[8];
    b.i.read(mg, 8);
    if (!b.i || std::string(mg, 8) != std::string(kMagic, 8))
      throw FileFormatError(path, "header", "not a munsat-run checkpoint");
    std::uint32_t ver = 0;
    b.pod(ver);
    b.str(text);
  }
  Scene scene = parse_scene(text, path, overrides);
  scene.positions.clear();  // the particles come from the checkpoint
  auto r = std::make_unique<Runner>(std::move(scene), std::move(o));
  r->read_checkpoint(path);
  if (r->wet_) {
    // the capillary pressure in force at the checkpoint: the last wet stage started so far
    const StageState& s = r->st;
    for (int k = std::min(s.index, static_cast<std::int32_t>(r->sc.stages.size()) - 1); k >= 0; --k) {
      const StageSpec& ss = r->sc.stages[static_cast<std::size_t>(k)];
      if (ss.type != "wet" || (k == s.index && !s.started && !s.finished_all)) continue;
      const bool nb = r->eng.need_build;  // same list state as the uninterrupted run
      r->wet_->set_capillary_pressure(r->eng, ss.u_c, ss.key + ".u_c");
      r->wet_->restore_bridges(r->eng);
      r->eng.need_build = nb;
      break;
    }
  }
  if (r->st.started && r->st.index < static_cast<std::int32_t>(r->sc.stages.size())) {
    const double d = r->sc.stages[static_cast<std::size_t>(r->st.index)].damping;  // the running stage's damping
    if (std::isfinite(d)) r->eng.par.damping = d;
  }
  r->csv_header_needed_ = false;
  r->resumed_ = true;
  return r;
}

void Runner::write_vtk() {
  const std::string dir = sc.out_dir;
  std::filesystem::create_directories(dir.empty() ? "." : dir);
  const std::size_t n = eng.p.size();
  const std::string pname = fmt::format("particles_{:06d}.vtu", vtk_frame);
  const std::string cname = fmt::format("contacts_{:06d}.vtu", vtk_frame);
  std::vector<Vec3> x(n);
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 s(eng.p.s[0][k], eng.p.s[1][k], eng.p.s[2][k]);
    for (int d = 0; d < 3; ++d) s[d] -= std::floor(s[d]);
    x[k] = eng.H * s;
  }
  {
    std::ofstream o(path_join(dir, pname));
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid><Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n<Points>"
      << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (auto& p : x) o << fmt::format("{:.9g} {:.9g} {:.9g}\n", p[0], p[1], p[2]);
    o << "</DataArray></Points>\n<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << k << "\n";
    o << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << k + 1 << "\n";
    o << "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << "1\n";
    o << "</DataArray></Cells>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n"
      << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << fmt::format("{:.9g}\n", eng.p.r[k]);
    o << "</DataArray><DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << eng.p.id[k] << "\n";
    o << "</DataArray><DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 v = Vec3(eng.p.v[0][k], eng.p.v[1][k], eng.p.v[2][k]) + eng.L * x[k];
      o << fmt::format("{:.9g} {:.9g} {:.9g}\n", v[0], v[1], v[2]);
    }
    o << "</DataArray><DataArray type=\"Float64\" Name=\"force\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << fmt::format("{:.9g} {:.9g} {:.9g}\n", eng.p.f[0][k], eng.p.f[1][k], eng.p.f[2][k]);
    o << "</DataArray></PointData>\n</Piece></UnstructuredGrid></VTKFile>\n";
  }
  {
    std::vector<std::size_t> cs;
    for (std::size_t k = 0; k < eng.pairs.size(); ++k)
      if (eng.pairs.touching[k]) cs.push_back(k);
    std::ofstream o(path_join(dir, cname));
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid><Piece NumberOfPoints=\"" << 2 * cs.size() << "\" NumberOfCells=\"" << cs.size() << "\">\n"
      << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t k : cs) {
      const int i = eng.pairs.i[k], j = eng.pairs.j[k];
      const Vec3 ds(eng.p.s[0][j] - eng.p.s[0][i] + eng.pairs.shift[0][k], eng.p.s[1][j] - eng.p.s[1][i] + eng.pairs.shift[1][k],
                    eng.p.s[2][j] - eng.p.s[2][i] + eng.pairs.shift[2][k]);
      const Vec3 a = x[i], b = x[i] + eng.H * ds;
      o << fmt::format("{:.9g} {:.9g} {:.9g}\n{:.9g} {:.9g} {:.9g}\n", a[0], a[1], a[2], b[0], b[1], b[2]);
    }
    o << "</DataArray></Points>\n<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < cs.size(); ++k) o << 2 * k << " " << 2 * k + 1 << "\n";
    o << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < cs.size(); ++k) o << 2 * k + 2 << "\n";
    o << "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < cs.size(); ++k) o << "3\n";
    o << "</DataArray></Cells>\n<CellData Scalars=\"normal_force\" Vectors=\"force\">\n"
      << "<DataArray type=\"Float64\" Name=\"normal_force\" format=\"ascii\">\n";
    for (std::size_t k : cs) o << fmt::format("{:.9g}\n", eng.pairs.out[k].fn);
    o << "</DataArray><DataArray type=\"Float64\" Name=\"force\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t k : cs) o << fmt::format("{:.9g} {:.9g} {:.9g}\n", eng.pairs.out[k].fx, eng.pairs.out[k].fy, eng.pairs.out[k].fz);
    o << "</DataArray></CellData>\n</Piece></UnstructuredGrid></VTKFile>\n";
  }
  frame_times.push_back(eng.time);
  ++vtk_frame;
  for (const char* kind : {"particles", "contacts"}) {
    std::ofstream o(path_join(dir, std::string(kind) + ".pvd"));
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
    for (std::size_t f = 0; f < frame_times.size(); ++f)
      o << fmt::format("<DataSet timestep=\"{:.9g}\" part=\"0\" file=\"{}_{:06d}.vtu\"/>\n", frame_times[f], kind, f);
    o << "</Collection>\n</VTKFile>\n";
  }
}

void Runner::export_packing(const std::string& path) const {
  std::ofstream o(path);
  if (!o) throw InputError("--export-packing", path, "a writable path");
  o << "# munsat-run packing: line 2 = cell matrix H (row-major, columns = edge vectors, m); then x y z r (m)\n";
  o << fmt::format("{:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", eng.H(0, 0), eng.H(0, 1),
                   eng.H(0, 2), eng.H(1, 0), eng.H(1, 1), eng.H(1, 2), eng.H(2, 0), eng.H(2, 1), eng.H(2, 2));
  std::vector<std::size_t> order(eng.p.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[static_cast<std::size_t>(eng.p.id[k])] = k;
  for (std::size_t k : order) {
    Vec3 s(eng.p.s[0][k], eng.p.s[1][k], eng.p.s[2][k]);
    for (int d = 0; d < 3; ++d) s[d] -= std::floor(s[d]);
    const Vec3 x = eng.H * s;
    o << fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", x[0], x[1], x[2], eng.p.r[k]);
  }
}

int Runner::run() {
  const int threads = opt.threads > 0 ? opt.threads : static_cast<int>(sc.threads);
  if (threads > 0) omp_set_num_threads(threads);
  const char* simd = Engine::simd_variant();  // before any output is opened (a bad MUNSAT_SIMD fails here)
  if (!sc.out_dir.empty() && sc.out_dir != ".") std::filesystem::create_directories(sc.out_dir);
  if (!sc.csv.empty()) {
    const auto mode = resumed_ ? std::ios::app : std::ios::trunc;
    csv_ = std::make_unique<std::ofstream>(path_join(sc.out_dir, sc.csv), std::ios::out | mode);
    if (!*csv_) throw InputError("output.csv", path_join(sc.out_dir, sc.csv), "a writable path");
  }
  if (!sc.hdf5.empty()) {
    std::vector<std::string> cols = h5_columns();
    if (wet_)
      for (const auto& c : wet_columns()) cols.push_back(c);
    h5_ = std::make_unique<Hdf5Series>(path_join(sc.out_dir, sc.hdf5), cols, resumed_);
  }
  wall0_ = last_progress_ = stage_wall0_ = wall_now();
  step_at_progress_ = stage_step0_ = eng.step;
  const std::string ck = checkpoint_path();
  while (!st.finished_all) {
    if (!st.started) {
      start_stage();
      if (sc.stages[st.index].type == "generate") {
        ++st.index;
        st.started = false;
        if (st.index >= static_cast<int>(sc.stages.size())) st.finished_all = true;
        continue;
      }
    }
    if (opt.stop_after >= 0 && eng.step >= opt.stop_after) {
      write_checkpoint(ck);
      if (!opt.quiet) fmt::print("stopped at step {}; checkpoint {}\n", eng.step, ck);
      return 1;
    }
    if (sc.checkpoint_every > 0 && eng.step > 0 && eng.step % sc.checkpoint_every == 0) write_checkpoint(ck);
    const StageSpec* s = &sc.stages[st.index];
    const bool meas = eng.step % sc.every == 0;
    const bool vtk = sc.vtk_every > 0 && eng.step % sc.vtk_every == 0;
    const bool strain_end = (s->type == "strain_path" && eps_norm_of(st.eps) >= s->target) ||
                            (s->type == "triaxial" && st.eps[0] >= s->target_eps1) || st.stage_step >= s->max_steps;
    eng.want_sums_ = is_servo(*s) || meas || strain_end || vtk;
    eng.compute_forces();
    if (meas) write_row(measure());
    if (vtk) write_vtk();
    bool ended = false;
    while (stage_done(*s)) {
      Measure m = measure();
      if (!meas) write_row(m);
      stage_ends_.push_back(m);
      if (!opt.quiet) {
        const double sw = wall_now() - stage_wall0_;
        const double ssteps = static_cast<double>(eng.step - stage_step0_);
        const double steady = st.stage_step > 20 ? wall_now() - stage_wall20_ : 0.0;
        fmt::print("stage {} {}: done at step {} (t = {:.4g} s): p {:.3f} kPa, q {:.3f} kPa, porosity {:.4f}, "
                   "coordination {:.3f} (mechanical {:.3f}), unbalanced {:.3g}; wall {:.3f} s, {:.1f} steps/s, "
                   "{} contacts; steady wall {:.4f} s for the last {} steps\n",
                   s->file_index, s->type, eng.step, eng.time, m.p / 1e3, m.q / 1e3, m.porosity, m.z, m.z_mech, m.unbalanced,
                   sw, sw > 0 ? ssteps / sw : 0.0, m.n_contacts, steady, st.stage_step > 20 ? st.stage_step - 20 : 0);
      }
      ++st.index;
      st.started = false;
      if (st.index >= static_cast<int>(sc.stages.size())) { st.finished_all = true; ended = true; break; }
      start_stage();
      s = &sc.stages[st.index];
    }
    if (ended) break;
    control(*s);
    eng.integrate();
    for (int k = 0; k < 3; ++k) st.eps[k] += -eng.L(k, k) * eng.dt;
    ++st.stage_step;
    if (st.stage_step == 20) stage_wall20_ = wall_now();
    progress(*s, false);
  }
  if (sc.vtk_every > 0) write_vtk();
  write_checkpoint(ck);
  if (!opt.export_packing.empty()) export_packing(opt.export_packing);
  if (!opt.quiet && !stage_ends_.empty()) {
    const Measure& m = stage_ends_.back();
    const double wall = wall_now() - wall0_;
    fmt::print("munsat-run: finished {} stages, {} steps in {:.2f} s ({:.0f} steps/s, {} list builds, {} pairs in the list, "
               "{} thread(s), {} kernels)\n",
               sc.stages.size(), eng.step, wall, wall > 0 ? static_cast<double>(eng.step) / wall : 0.0, eng.n_rebuilds,
               eng.pairs.size(), omp_get_max_threads(), simd);
    fmt::print("  final: p_cont = {:.3f} kPa, q_cont = {:.3f} kPa, porosity = {:.4f}, coordination = {:.3f} "
               "(mechanical {:.3f}, {} rattlers of {}), ||eps|| = {:.4g}, eps_v = {:.4g}\n",
               m.p / 1e3, m.q / 1e3, m.porosity, m.z, m.z_mech, m.n_rattlers, eng.p.size(), m.eps_norm, m.eps_v);
    if (m.wet) {
      double pc = 0, qc = 0, p4 = 0, q4 = 0, pt = 0, qt = 0, pb = 0, qb = 0;
      p_q(m.w.sigma_cap, pc, qc);
      p_q(m.w.sigma_cap_eq4, p4, q4);
      p_q(m.w.sigma_total, pt, qt);
      p_q(m.w.bishop, pb, qb);
      fmt::print("  wet: u_c = {:.6g} Pa, {} bridges, S_r = {:.4g} %, p_cap = {:.3f} kPa, q_cap = {:.3f} kPa (Eq. 5), "
                 "Bishop p = {:.3f} kPa (Eq. 10), total p = {:.3f} kPa, q = {:.3f} kPa (Eq. 2)\n"
                 "       Eq. 4: p_cap = {:.3f} kPa, q_cap = {:.3f} kPa; relative difference to Eq. 5 with the bridges' own "
                 "lengths {:.2e} (overlaps make the real branch vectors {:.2e} shorter)\n",
                 m.w.u_c, m.w.n_bridges, 100.0 * m.w.S_r, pc / 1e3, qc / 1e3, pb / 1e3, pt / 1e3, qt / 1e3, p4 / 1e3,
                 q4 / 1e3, m.w.rel_eq4_eq5, m.w.rel_overlap);
    }
    if (!ck.empty()) fmt::print("  checkpoint: {}\n", ck);
    if (csv_) fmt::print("  time series: {}\n", path_join(sc.out_dir, sc.csv));
  }
  return 0;
}

}  // namespace munsat::runtime
