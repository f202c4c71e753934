// munsat._core.scene_text / run: DEM scenes and runs of munsat-run, in-process.
//
// A scene is (kind, source, overrides): kind "default" (the embedded scene), "file" (a TOML file,
// read as munsat-run reads it) or "text" (TOML text); overrides are --set strings. Each call parses
// it with the command line's functions, so errors and the checkpoint's scene text are the same.
// run() releases the GIL, collects every output row (the time series), calls on_output(step, row)
// with the GIL at each output row, and while catch_sigint is set turns SIGINT into the runner's stop
// request (a checkpoint at the next step, as --stop-after); the previous handler is restored after.
#include <omp.h>

#include <atomic>
#include <csignal>
#include <optional>

#include "common/input_error.hpp"
#include "python/src/bindings.hpp"
#include "runtime/cli.hpp"
#include "runtime/output_columns.hpp"
#include "runtime/runner.hpp"
#include "runtime/scene.hpp"
#include "runtime/vtk_output.hpp"

namespace munsat::python {

namespace {

using runtime::Measure;
using runtime::Runner;
using runtime::Scene;

Scene parse(const std::string& kind, const std::string& source, const std::vector<std::string>& overrides) {
  if (kind == "default") return runtime::parse_scene(runtime::default_scene_text(), "default scene", overrides);
  if (kind == "file") return runtime::load_scene_file(source, overrides);
  if (kind == "text") return runtime::parse_scene(source, "scene text", overrides);
  throw InputError("scene kind", kind, "default | file | text");
}

std::atomic<bool> g_sigint{false};
extern "C" void on_sigint(int) { g_sigint.store(true); }

// SIGINT -> g_sigint while alive (the previous action restored at the end).
class SigintToStop {
 public:
  explicit SigintToStop(bool active) : active_(active) {
    if (!active_) return;
    g_sigint.store(false);
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &previous_);
  }
  ~SigintToStop() {
    if (active_) sigaction(SIGINT, &previous_, nullptr);
  }
  SigintToStop(const SigintToStop&) = delete;
  SigintToStop& operator=(const SigintToStop&) = delete;

 private:
  bool active_;
  struct sigaction previous_ {};
};

// One output row as a dict {column name: value} (the registry's columns of this scene).
py::dict row_dict(const Measure& m) {
  py::dict d;
  for (const runtime::OutputColumn* c : runtime::scene_columns(m.wet)) {
    if (c->format == runtime::OutputColumn::Format::text) d[c->name.c_str()] = m.stage_type;
    else if (c->format == runtime::OutputColumn::Format::integer) d[c->name.c_str()] = static_cast<long long>(c->value(m));
    else d[c->name.c_str()] = c->value(m);
  }
  return d;
}

py::dict time_series(const std::vector<Measure>& rows, bool wet) {
  py::dict d;
  for (const runtime::OutputColumn* c : runtime::scene_columns(wet)) {
    if (c->format == runtime::OutputColumn::Format::text) {
      py::list l;
      for (const Measure& m : rows) l.append(m.stage_type);
      d[c->name.c_str()] = py::module_::import("numpy").attr("array")(l);
    } else if (c->format == runtime::OutputColumn::Format::integer) {
      py::array_t<std::int64_t> a(static_cast<py::ssize_t>(rows.size()));
      for (std::size_t k = 0; k < rows.size(); ++k) a.mutable_data()[k] = static_cast<std::int64_t>(c->value(rows[k]));
      d[c->name.c_str()] = a;
    } else {
      py::array_t<double> a(static_cast<py::ssize_t>(rows.size()));
      for (std::size_t k = 0; k < rows.size(); ++k) a.mutable_data()[k] = c->value(rows[k]);
      d[c->name.c_str()] = a;
    }
  }
  return d;
}

template <class T>
py::array_t<T> array(std::size_t n, std::size_t width = 1) {
  return width == 1 ? py::array_t<T>(static_cast<py::ssize_t>(n))
                    : py::array_t<T>({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(width)});
}

// Final state: particles in output order (by id), contacts and bridges with the particles' ids.
py::dict final_state(const Runner& r) {
  const runtime::Engine& eng = r.eng;
  const std::size_t n = eng.size();
  const runtime::Particles& p = eng.particles();
  auto id = array<std::int64_t>(n);
  auto pos = array<double>(n, 3), vel = array<double>(n, 3);
  auto rad = array<double>(n);
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[static_cast<std::size_t>(p.id[k])] = k;
  for (std::size_t o = 0; o < n; ++o) {
    const std::size_t k = order[o];
    runtime::Vec3 s(p.s[0][k], p.s[1][k], p.s[2][k]);
    for (int d = 0; d < 3; ++d) s[d] -= std::floor(s[d]);
    const runtime::Vec3 x = eng.H * s;
    const runtime::Vec3 v = runtime::Vec3(p.v[0][k], p.v[1][k], p.v[2][k]) + eng.L * x;  // affine part included
    id.mutable_data()[o] = p.id[k];
    rad.mutable_data()[o] = p.r[k];
    for (int d = 0; d < 3; ++d) {
      pos.mutable_data()[3 * o + d] = x[d];
      vel.mutable_data()[3 * o + d] = v[d];
    }
  }
  py::dict particles;
  particles["id"] = id;
  particles["position_m"] = pos;
  particles["radius_m"] = rad;
  particles["velocity_m_per_s"] = vel;

  const auto& P = eng.pairs;
  std::vector<std::size_t> touching;
  for (std::size_t k = 0; k < P.size(); ++k)
    if (P.touching[k]) touching.push_back(k);
  auto ci = array<std::int64_t>(touching.size()), cj = array<std::int64_t>(touching.size());
  auto cf = array<double>(touching.size(), 3);
  auto cn = array<double>(touching.size()), cg = array<double>(touching.size());
  for (std::size_t c = 0; c < touching.size(); ++c) {
    const std::size_t k = touching[c];
    const int i = P.i[k], j = P.j[k];
    ci.mutable_data()[c] = p.id[i];
    cj.mutable_data()[c] = p.id[j];
    cf.mutable_data()[3 * c] = P.out[k].fx;
    cf.mutable_data()[3 * c + 1] = P.out[k].fy;
    cf.mutable_data()[3 * c + 2] = P.out[k].fz;
    cn.mutable_data()[c] = P.out[k].fn;
    cg.mutable_data()[c] = runtime::branch_vector(eng, k).norm() - p.r[i] - p.r[j];
  }
  py::dict contacts;
  contacts["i"] = ci;
  contacts["j"] = cj;
  contacts["force_N"] = cf;
  contacts["normal_force_N"] = cn;
  contacts["gap_m"] = cg;

  std::vector<runtime::Vec3> per_particle;
  std::vector<runtime::BridgeForce> bridges;
  runtime::bridge_forces(eng, per_particle, bridges);
  auto bi = array<std::int64_t>(bridges.size()), bj = array<std::int64_t>(bridges.size());
  auto bf = array<double>(bridges.size()), bg = array<double>(bridges.size());
  auto bc = array<bool>(bridges.size());
  for (std::size_t b = 0; b < bridges.size(); ++b) {
    const std::size_t k = bridges[b].k;
    bi.mutable_data()[b] = p.id[P.i[k]];
    bj.mutable_data()[b] = p.id[P.j[k]];
    bf.mutable_data()[b] = bridges[b].force;
    bg.mutable_data()[b] = bridges[b].gap;
    bc.mutable_data()[b] = bridges[b].contact;
  }
  py::dict br;
  br["i"] = bi;
  br["j"] = bj;
  br["capillary_force_N"] = bf;
  br["gap_m"] = bg;
  br["at_contact"] = bc;

  py::dict d;
  d["particles"] = particles;
  d["contacts"] = contacts;
  d["bridges"] = br;
  py::array_t<double> cell({py::ssize_t(3), py::ssize_t(3)});
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) cell.mutable_data()[3 * a + b] = eng.H(a, b);
  d["cell_m"] = cell;
  return d;
}

py::dict files_written(const Runner& r) {
  const Scene& sc = r.sc;
  py::dict f;
  auto path = [&](const std::string& name) -> py::object {
    if (name.empty()) return py::none();
    return py::str(runtime::path_join(sc.out_dir, name));
  };
  f["csv"] = path(sc.csv);
  f["hdf5"] = path(sc.hdf5);
  const std::string ck = r.checkpoint_path();
  f["checkpoint"] = ck.empty() ? py::object(py::none()) : py::object(py::str(ck));
  py::list vtk;
  if (sc.vtk_every > 0) {
    vtk.append(runtime::path_join(sc.out_dir, "particles.pvd"));
    vtk.append(runtime::path_join(sc.out_dir, "contacts.pvd"));
    if (r.wet()) vtk.append(runtime::path_join(sc.out_dir, "bridges.pvd"));
  }
  f["vtk"] = vtk;
  f["packing"] = r.opt.export_packing.empty() ? py::object(py::none()) : py::object(py::str(r.opt.export_packing));
  return f;
}

py::dict run(const std::string& kind, const std::string& source, const std::vector<std::string>& overrides,
             const std::string& resume, int threads, bool progress, py::object on_output, bool catch_sigint,
             std::int64_t stop_after, const std::string& export_packing) {
  if (threads < 0) throw InputError("threads", std::to_string(threads), "allowed threads >= 1, or None");
  std::vector<Measure> rows;
  runtime::RunOptions opt;
  opt.threads = threads;
  opt.quiet = !progress;
  opt.export_packing = export_packing;
  opt.stop_after = stop_after;
  opt.stop_request = &g_sigint;
  opt.pair_forces = true;  // final_state reads each contact's force
  const bool has_callback = !on_output.is_none();
  opt.on_row = [&rows, &on_output, has_callback](const Measure& m) {
    rows.push_back(m);
    if (!has_callback) return;
    py::gil_scoped_acquire gil;
    on_output(m.step, row_dict(m));  // a Python exception ends the run (error_already_set)
  };
  const int omp_threads_before = omp_get_max_threads();
  std::unique_ptr<Runner> r;
  int status = 0;
  {
    SigintToStop sigint(catch_sigint);
    if (!catch_sigint) g_sigint.store(false);
    py::gil_scoped_release release;
    try {
      r = resume.empty() ? runtime::prepare_runner(parse(kind, source, overrides), std::move(opt))
                         : Runner::from_checkpoint(resume, overrides, std::move(opt));
      status = r->run();
    } catch (...) {
      omp_set_num_threads(omp_threads_before);
      throw;
    }
    omp_set_num_threads(omp_threads_before);
  }
  py::dict d = final_state(*r);
  d["timeseries"] = time_series(rows, r->wet() != nullptr);
  d["files"] = files_written(*r);
  d["stopped"] = status != 0;
  d["interrupted"] = status != 0 && g_sigint.load();
  d["step"] = r->eng.step;
  d["time_s"] = r->eng.time;
  d["scene_text"] = r->sc.text;
  return d;
}

}  // namespace

void register_runs(py::module_& m) {
  m.def(
      "scene_text",
      [](const std::string& kind, const std::string& source, const std::vector<std::string>& overrides) {
        return parse(kind, source, overrides).text;
      },
      py::arg("kind"), py::arg("source"), py::arg("overrides"));
  m.def("default_scene_text", [] { return runtime::default_scene_text(); });
  m.def("output_columns", [] {
    py::list l;
    for (const auto& c : runtime::output_columns()) {
      py::dict d;
      d["name"] = c.name;
      d["unit"] = c.unit;
      d["meaning"] = c.meaning;
      d["wet"] = c.wet;
      l.append(d);
    }
    return l;
  });
  m.def("run", &run, py::arg("kind"), py::arg("source"), py::arg("overrides"), py::arg("resume"), py::arg("threads"),
        py::arg("progress"), py::arg("on_output"), py::arg("catch_sigint"), py::arg("stop_after"),
        py::arg("export_packing"));
}

}  // namespace munsat::python
