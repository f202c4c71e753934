#include "runtime/runner.hpp"
#include "runtime/omp_wait.hpp"
#include "runtime/scene_table.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "common/input_error.hpp"
#include "common/exit_status.hpp"
#include "runtime/checkpoint.hpp"
#include "runtime/near_pairs.hpp"
#include "runtime/health_check.hpp"
#include "runtime/output_columns.hpp"
#include "runtime/vtk_output.hpp"

namespace munsat::runtime {

namespace {
constexpr double kPi = 3.14159265358979323846;
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

std::string path_join(const std::string& dir, const std::string& file) {
  if (file.empty()) return file;
  if (file[0] == '/' || dir.empty() || dir == ".") return file;
  return (std::filesystem::path(dir) / file).string();
}

Runner::Runner(Scene scene, RunOptions o) : sc(std::move(scene)), opt(std::move(o)) {
  // Relative output and table paths refer to the directory of the first start, also on a resume
  // from elsewhere (the checkpoint records it).
  base_dir = opt.base_dir.empty() ? std::filesystem::current_path().string() : opt.base_dir;
  const auto resolve = [this](std::string& path) {
    if (!path.empty() && std::filesystem::path(path).is_relative()) path = (std::filesystem::path(base_dir) / path).string();
  };
  resolve(sc.out_dir);
  resolve(sc.table);
  eng.want_particle_forces = false;  // only the VTK frames read p.f: write_vtk materializes them
  // Pairs::out: read by the VTK frames (any step's pass may be the last before the final frame)
  // and the Python final state; a servo stage's passes skip it otherwise
  eng.want_pair_forces = sc.vtk_every > 0 || opt.pair_forces;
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
  ep.orientations = sc.orientations;
  ep.contact = sc.contact;
  eng.set_params(ep);
  if (!sc.positions.empty()) init_particles();
  if (sc.wet()) init_wet();
}

// Wet scenes: the table is loaded here, before any stage runs, so that a bad table, contact angle,
// radius range or u_c is reported at once; every wet stage's u_c is checked against the table.
// The engine switches to the wet kernel when the first wet stage starts. Dry scenes never get here.
void Runner::init_wet() {
  double rmin = sc.radius_min, rmax = sc.radius_max;
  if (!sc.positions.empty()) {
    rmin = rmax = sc.positions[0][3];
    for (const auto& P : sc.positions) { rmin = std::min(rmin, P[3]); rmax = std::max(rmax, P[3]); }
  }
  std::vector<std::size_t> wet_stages;
  for (std::size_t k = 0; k < sc.stages.size(); ++k)
    if (sc.stages[k].type == StageType::wet) wet_stages.push_back(k);
  auto key = [this](std::size_t k) { return sc.stages[k].key + ".u_c"; };
  const std::size_t k0 = wet_stages.front();
  std::string table = sc.table;
  if (table.empty() || table == "auto") {  // a table made for this scene (runtime/scene_table.hpp)
    SceneTableRequest req{sc.surface_tension, sc.contact_angle, rmin, rmax, {}, sc.table_tolerance};
    for (std::size_t k : wet_stages) {
      if (!(sc.stages[k].u_c > 0.0)) throw InputError(key(k), fmt::format("{}", sc.stages[k].u_c), "> 0 (Pa)");
      req.u_c.push_back(sc.stages[k].u_c);
    }
    if (!(rmin > 0) || !(rmax >= rmin))
      throw InputError("particles.radius_min/radius_max", fmt::format("[{}, {}]", rmin, rmax), "0 < min <= max (m)");
    table = scene_table(req, default_table_cache()).path;
  }
  wet_ = std::make_unique<WetCoupling>(table, sc.surface_tension, sc.contact_angle, rmin, rmax, sc.stages[k0].u_c,
                                       key(k0));
  for (std::size_t k : wet_stages)
    if (k != k0) wet_->check_capillary_pressure(sc.stages[k].u_c, key(k));
}

void Runner::init_particles() {
  eng.H = Mat3::Zero();
  for (int d = 0; d < 3; ++d) eng.H(d, d) = sc.cell_size[d];
  if (!sc.file.empty())
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) eng.H(a, b) = sc.cell_matrix[3 * a + b];
  const Mat3 Hi = eng.H.inverse();
  Particles& p = eng.edit_particles();
  for (std::size_t k = 0; k < sc.positions.size(); ++k) {
    const auto& P = sc.positions[k];
    const Vec3 s = Hi * Vec3(P[0], P[1], P[2]);
    p.add(s, P[3], sc.density, static_cast<std::int64_t>(k));
  }
  eng.need_build = true;
  eng.invalidate_kinematics();
  eng.update_dt();
}

Measure Runner::measure() {
  Measure m;
  m.step = eng.step;
  m.time = eng.time;
  const bool running = st.index < static_cast<int>(sc.stages.size());
  m.stage = running ? sc.stages[st.index].file_index : st.index;
  m.stage_type = running ? std::string(stage_name(sc.stages[st.index].type)) : "end";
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
  m.z_near = std::numeric_limits<double>::quiet_NaN();
  if (std::isfinite(sc.near_range) && eng.size() > 0)
    m.z_near = 2.0 * static_cast<double>(count_near_pairs(eng.particles(), eng.H, sc.near_range)) / static_cast<double>(eng.size());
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

void Runner::write_row(const Measure& m) {
  write_files(m);
  if (opt.on_row) opt.on_row(m);
}

void Runner::write_files(const Measure& m) {
  if (h5_) {
    h5_->append_row(hdf5_row(m));
    hdf5_rows = h5_->rows();
  }
  if (!csv_) return;
  if (csv_header_needed_) {
    csv_->append(csv_header(m.wet) + "\n");
    csv_header_needed_ = false;
  }
  if (m.wet && m.w.check_flag && !opt.quiet)
    fmt::print("WARNING: step {}: Eq. 4 and Eq. 5 differ by {:.3g} (relative) > {:.1g}, above the lookup's error bound\n",
               m.step, m.w.rel_eq4_eq5, WetCoupling::check_tolerance);
  csv_->append(csv_row(m) + "\n");
  csv_bytes = csv_->size();
}

std::string Runner::table_digest() const { return wet_ ? wet_->lookup().slice().metadata().content_digest : ""; }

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
  if (holds_isotropic_stress(s.type)) {
    double err = 0.0;
    for (int k = 0; k < 3; ++k) err = std::max(err, std::abs(S(k, k) - st.target_p) / st.target_p);
    what = fmt::format("p {:.3f} kPa  stress err {:.2e}  unbal {:.2e}  porosity {:.4f}", p / 1e3, err, eng.unbalanced,
                       eng.porosity());
    // the stage's own convergence measure (stage_done: both below their tolerances), and its max_steps
    const double c = std::max(eng.unbalanced / s.unbalanced_tol, err / s.stress_tol);
    const double trend = eta_.steps_left(st.index, eng.step, c);
    const double cap = static_cast<double>(std::max<std::int64_t>(0, s.max_steps - st.stage_step));
    if (sps > 0 && std::isfinite(trend) && trend < cap) eta = fmt::format("{:.0f} s (c = {:.3g}, falling)", trend / sps, c);
    else if (sps > 0 && std::isfinite(trend)) eta = fmt::format("{:.0f} s (max_steps; c = {:.3g})", cap / sps, c);
    else if (sps > 0) eta = fmt::format("<= {:.0f} s (max_steps; c = {:.3g}, not falling)", cap / sps, c);
  } else {
    const bool path = s.type == StageType::strain_path;
    const double cur = path ? eps_norm_of(st.eps) : st.eps[0];
    const double tgt = path ? s.target : s.target_eps1;
    const double lat = s.R > 0 ? -0.5 / s.R : 0.0;
    const double per_step = s.rate * eng.dt * (path ? eps_norm_of(Vec3(1.0, lat, lat)) : 1.0);
    if (sps > 0 && per_step > 0) eta = fmt::format("{:.0f} s", (tgt - cur) / per_step / sps);
    what = fmt::format("strain {:.3e}/{:.3e}  p {:.3f} kPa  q {:.3f} kPa", cur, tgt, p / 1e3, q / 1e3);
  }
  fmt::print("[{} {}] step {}  {}  {:.0f} steps/s  ETA {}\n", s.file_index, stage_name(s.type), eng.step, what, sps, eta);
  std::fflush(stdout);
}

std::string Runner::checkpoint_path() const {
  if (!opt.checkpoint_override.empty()) return opt.checkpoint_override;
  if (sc.checkpoint.empty()) return "";
  return path_join(sc.out_dir, sc.checkpoint);
}

void Runner::write_checkpoint(const std::string& path) const { runtime::write_checkpoint(*this, path); }

namespace {

// --set with --resume: the keys that may change (nothing the checkpointed state depends on), and
// those of stages that have not started yet. Any other key is refused, naming it.
constexpr const char* kResumeKeys[] = {"integrator.threads", "output.progress_interval", "output.checkpoint_every"};

void check_resume_overrides(const CheckpointHeader& h, const std::vector<std::string>& overrides,
                            const std::string& path) {
  if (overrides.empty()) return;
  const Scene stored = parse_scene(h.scene_text, path, {});
  const bool in_range = !h.finished_all && h.stage_index >= 0 && h.stage_index < static_cast<int>(stored.stages.size());
  const int current = in_range ? stored.stages[static_cast<std::size_t>(h.stage_index)].file_index : -1;
  const std::string allowed = fmt::format(
      "with --resume only {}, {}, {} and the keys of stages not started yet (stage.N with N > {}{}) may change",
      kResumeKeys[0], kResumeKeys[1], kResumeKeys[2], current, h.stage_started || current < 0 ? "" : " - 1");
  for (const std::string& ov : overrides) {
    const std::string key = ov.substr(0, ov.find('='));
    bool ok = std::find(std::begin(kResumeKeys), std::end(kResumeKeys), key) != std::end(kResumeKeys);
    if (!ok && key.rfind("stage.", 0) == 0 && in_range) {
      const std::string rest = key.substr(6);
      char* end = nullptr;
      const long n = std::strtol(rest.c_str(), &end, 10);
      ok = end != rest.c_str() && *end == '.' && (n > current || (n == current && !h.stage_started));
    }
    if (!ok) throw InputError("--set " + key, ov.substr(std::min(ov.size(), key.size() + 1)), allowed);
  }
}

}  // namespace

std::unique_ptr<Runner> Runner::from_checkpoint(const std::string& path, const std::vector<std::string>& overrides,
                                                RunOptions o) {
  const CheckpointHeader h = read_checkpoint_header(path);
  check_resume_overrides(h, overrides, path);
  Scene scene = parse_scene(h.scene_text, path, overrides);
  scene.positions.clear();  // the particles come from the checkpoint
  o.base_dir = h.base_dir;
  auto r = std::make_unique<Runner>(std::move(scene), std::move(o));
  if ((r->wet_ != nullptr) != !h.table_digest.empty())
    throw InputError("--set", overrides.empty() ? std::string("(none)") : fmt::format("{}", fmt::join(overrides, " ")),
                     fmt::format("settings that keep the run {} as in the checkpoint {}: its output columns and "
                                 "its table are fixed when it starts (branch dry and wet tests from separate "
                                 "preparations)", h.table_digest.empty() ? "dry" : "wet", path));
  if (r->table_digest() != h.table_digest)
    throw InputError("material.table", r->sc.table,
                     fmt::format("content digest {} differs from {} recorded in the checkpoint {}: the table was "
                                 "replaced since the run started (resume with the table the run used)",
                                 r->table_digest(), h.table_digest, path));
  read_checkpoint(*r, path);
  if (r->wet_) {
    // the capillary pressure in force at the checkpoint: the last wet stage started so far
    const StageState& s = r->st;
    for (int k = std::min(s.index, static_cast<std::int32_t>(r->sc.stages.size()) - 1); k >= 0; --k) {
      const StageSpec& ss = r->sc.stages[static_cast<std::size_t>(k)];
      if (ss.type != StageType::wet || (k == s.index && !s.started && !s.finished_all)) continue;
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
  r->csv_header_needed_ = r->csv_bytes == 0;
  r->resumed_ = true;
  return r;
}

void Runner::write_vtk() {
  eng.materialize_forces();
  write_vtk_frame(eng, wet_ != nullptr, sc.out_dir, vtk_frame++, frame_times);
}

void Runner::export_packing(const std::string& path) const {
  std::ostringstream o;
  o << "# munsat-run packing: line 2 = cell matrix H (row-major, columns = edge vectors, m); then x y z r (m)\n";
  o << fmt::format("{:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", eng.H(0, 0), eng.H(0, 1),
                   eng.H(0, 2), eng.H(1, 0), eng.H(1, 1), eng.H(1, 2), eng.H(2, 0), eng.H(2, 1), eng.H(2, 2));
  const Particles& p = eng.particles();
  std::vector<std::size_t> order(p.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[static_cast<std::size_t>(p.id[k])] = k;
  for (std::size_t k : order) {
    Vec3 s(p.s[0][k], p.s[1][k], p.s[2][k]);
    for (int d = 0; d < 3; ++d) s[d] -= std::floor(s[d]);
    const Vec3 x = eng.H * s;
    o << fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", x[0], x[1], x[2], p.r[k]);
  }
  write_file_atomically(path, o.str());
}

void Runner::print_stage_end(const StageSpec& s, const Measure& m) {
  const double sw = wall_now() - stage_wall0_;
  const double ssteps = static_cast<double>(eng.step - stage_step0_);
  // no steady-state timing for a stage of 20 steps or fewer, or one resumed after its 20th step
  const bool timed = stage_wall20_ > 0.0;
  const double steady = timed ? stage_wall_last_ - stage_wall20_ : 0.0;
  fmt::print("stage {} {}: done at step {} (t = {:.4g} s): p {:.3f} kPa, q {:.3f} kPa, porosity {:.4f}, "
             "coordination {:.3f} (mechanical {:.3f}), unbalanced {:.3g}; wall {:.3f} s, {:.1f} steps/s, "
             "{} contacts; steady wall {:.4f} s for the last {} steps\n",
             s.file_index, stage_name(s.type), eng.step, eng.time, m.p / 1e3, m.q / 1e3, m.porosity, m.z, m.z_mech,
             m.unbalanced, sw, sw > 0 ? ssteps / sw : 0.0, m.n_contacts, steady,
             timed ? st.stage_step - 20 : 0);
}

namespace {
// "" unless the run went on with one thread for part of its steps (a busy machine)
std::string one_thread_note(const ThreadGovernor& g) {
  const double f = g.fraction_one_thread();
  if (f <= 0.0) return "";
  const std::string share = f < 0.01 ? std::string("under 1 %") : fmt::format("{:.0f} %", 100.0 * f);
  return fmt::format(" (1 thread in {} of the steps: faster on this busy machine)", share);
}
}  // namespace

void Runner::print_summary(const char* simd, const std::string& ck) {
  const Measure& m = stage_ends_.back();
  const double wall = wall_now() - wall0_;
  fmt::print("munsat-run: finished {} stages, {} steps in {:.2f} s ({:.0f} steps/s, {} list builds, {} pairs in the list, "
             "{} thread(s){}, {}, {} kernels)\n",
             sc.stages.size(), eng.step, wall, wall > 0 ? static_cast<double>(eng.step) / wall : 0.0, eng.n_rebuilds,
             eng.pairs.size(), eng.thread_governor().requested(), one_thread_note(eng.thread_governor()),
             omp_wait_description(), simd);
  fmt::print("  final: p_cont = {:.3f} kPa, q_cont = {:.3f} kPa, porosity = {:.4f}, coordination = {:.3f} "
             "(mechanical {:.3f}, {} rattlers of {}), ||eps|| = {:.4g}, eps_v = {:.4g}\n",
             m.p / 1e3, m.q / 1e3, m.porosity, m.z, m.z_mech, m.n_rattlers, eng.size(), m.eps_norm, m.eps_v);
  if (m.wet) {
    std::int64_t at_gap = 0;
    for (std::size_t k = 0; k < eng.pairs.size(); ++k) at_gap += eng.pairs.bridge[k] && !eng.pairs.touching[k];
    double pc = 0, qc = 0, p4 = 0, q4 = 0, pt = 0, qt = 0, pb = 0, qb = 0;
    p_q(m.w.sigma_cap, pc, qc);
    p_q(m.w.sigma_cap_eq4, p4, q4);
    p_q(m.w.sigma_total, pt, qt);
    p_q(m.w.bishop, pb, qb);
    fmt::print("  wet: u_c = {:.6g} Pa, {} bridges ({} at a gap), S_r = {:.4g} %, p_cap = {:.3f} kPa, q_cap = {:.3f} kPa "
               "(Eq. 5), Bishop p = {:.3f} kPa (Eq. 10), total p = {:.3f} kPa, q = {:.3f} kPa (Eq. 2)\n"
               "       Eq. 4: p_cap = {:.3f} kPa, q_cap = {:.3f} kPa; relative difference to Eq. 5 with the bridges' own "
               "lengths {:.2e} (overlaps make the real branch vectors {:.2e} shorter)\n",
               m.w.u_c, m.w.n_bridges, at_gap, 100.0 * m.w.S_r, pc / 1e3, qc / 1e3, pb / 1e3, pt / 1e3, qt / 1e3, p4 / 1e3,
               q4 / 1e3, m.w.rel_eq4_eq5, m.w.rel_overlap);
  }
  if (!ck.empty()) fmt::print("  checkpoint: {}\n", ck);
  if (csv_) fmt::print("  time series: {}\n", path_join(sc.out_dir, sc.csv));
}

int Runner::run() {
  const int threads = opt.threads > 0 ? opt.threads : static_cast<int>(sc.threads);
  if (threads > 0) omp_set_num_threads(threads);
  const char* simd = Engine::simd_variant();  // before any output is opened (a bad MUNSAT_SIMD fails here)
  if (opt.stop_in_stage >= 0 && (sc.stages.empty() || sc.stages.back().file_index < opt.stop_in_stage))
    throw InputError("--stop-in-stage", std::to_string(opt.stop_in_stage),
                     fmt::format("a [[stage]] index of the scene, 0 to {}", sc.stages.empty() ? 0 : sc.stages.back().file_index));
  {
    std::error_code ec;
    if (!sc.out_dir.empty()) std::filesystem::create_directories(sc.out_dir, ec);
    if (ec) throw InputError("output.dir", sc.out_dir, "a directory that can be created: " + ec.message());
  }
  // A resumed run keeps what the checkpoint's rows were and drops what was written after it.
  if (!sc.csv.empty())
    csv_ = std::make_unique<AppendFile>(path_join(sc.out_dir, sc.csv), resumed_ ? static_cast<long long>(csv_bytes) : -1);
  if (!sc.hdf5.empty()) {
    h5_ = std::make_unique<Hdf5Series>(path_join(sc.out_dir, sc.hdf5), hdf5_columns(wet_ != nullptr), resumed_);
    if (resumed_) h5_->truncate_to(hdf5_rows);
  }
  wall0_ = last_progress_ = stage_wall0_ = wall_now();
  step_at_progress_ = stage_step0_ = eng.step;
  const std::string ck = checkpoint_path();
  const bool resumed_after_end = resumed_ && st.finished_all;
  const auto next_stage = [this]() {  // false after the last stage
    ++st.index;
    st.started = false;
    if (st.index >= static_cast<int>(sc.stages.size())) st.finished_all = true;
    return !st.finished_all;
  };
  while (!st.finished_all) {
    if (!st.started) {
      start_stage();
      if (sc.stages[st.index].type == StageType::generate) {
        next_stage();
        continue;
      }
    }
    const bool in_stop_stage = opt.stop_in_stage >= 0 && st.stage_step >= 1 &&
                               sc.stages[st.index].file_index >= opt.stop_in_stage;
    if ((opt.stop_after >= 0 && eng.step >= opt.stop_after) || in_stop_stage ||
        (opt.stop_request && opt.stop_request->load(std::memory_order_relaxed))) {
      write_checkpoint(ck);
      if (!opt.quiet) fmt::print("stopped at step {}; checkpoint {}\n", eng.step, ck);
      return 1;
    }
    if (sc.checkpoint_every > 0 && eng.step > 0 && eng.step % sc.checkpoint_every == 0) write_checkpoint(ck);
    const StageSpec* s = &sc.stages[st.index];
    const bool meas = eng.step % sc.every == 0;
    const bool vtk = sc.vtk_every > 0 && eng.step % sc.vtk_every == 0;
    const bool strain_end = strain_target_reached(*s) || st.stage_step >= s->max_steps;
    eng.want_sums = is_servo(s->type) || meas || strain_end || vtk;
    eng.compute_forces();
    if (meas) write_row(measure());
    if (vtk) write_vtk();
    bool ended = false;
    while (stage_done(*s)) {
      Measure m = measure();
      if (!meas) write_row(m);
      stage_ends_.push_back(m);
      if (!opt.quiet) print_stage_end(*s, m);
      if (!next_stage()) { ended = true; break; }
      start_stage();
      s = &sc.stages[st.index];
    }
    if (ended) break;
    control(*s);
    if (!dt_checked_) {
      const std::string warning = check_time_step(eng, sc.dt);
      if (!warning.empty()) std::fprintf(stderr, "munsat-run: %s\n", warning.c_str());
      dt_checked_ = true;
    }
    eng.integrate();
#ifndef MUNSAT_NO_HEALTH_CHECK
    check_health(eng, eng.want_sums);  // RunFailure (exit status 3) at the step a blow-up shows
#endif
    for (int k = 0; k < 3; ++k) st.eps[k] += -eng.L(k, k) * eng.dt;
    ++st.stage_step;
    stage_wall_last_ = wall_now();
    if (st.stage_step == 20) stage_wall20_ = stage_wall_last_;
    progress(*s, false);
  }
  // A run resumed from its final checkpoint has every output already: the final frame and the
  // checkpoint are written once, as in the uninterrupted run.
  if (!resumed_after_end) {
    if (sc.vtk_every > 0) write_vtk();
    write_checkpoint(ck);
  }
  if (!opt.export_packing.empty()) export_packing(opt.export_packing);
  if (!opt.quiet && !stage_ends_.empty()) print_summary(simd, ck);
  return 0;
}

}  // namespace munsat::runtime
