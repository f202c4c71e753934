#include "runtime/checkpoint.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <iterator>

#include <fmt/format.h>

#include "common/atomic_file.hpp"
#include "common/exit_status.hpp"
#include "common/input_error.hpp"
#include "runtime/runner.hpp"

namespace munsat::runtime {

namespace {

std::uint32_t crc32_of(const char* p, std::size_t n) {
  uLong c = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const uInt chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    c = crc32(c, reinterpret_cast<const Bytef*>(p), chunk);
    p += chunk;
    n -= chunk;
  }
  return static_cast<std::uint32_t>(c);
}

struct Writer {
  std::string o;  // the content, written to the file in one piece at the end
  void bytes(const void* p, std::size_t n) { o.append(static_cast<const char*>(p), n); }
  template <class T> void pod(const T& x) { bytes(&x, sizeof(T)); }
  template <class T> void vec(const std::vector<T>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    bytes(v.data(), v.size() * sizeof(T));
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    bytes(s.data(), s.size());
  }
  void mat(const Mat3& m) { for (int k = 0; k < 9; ++k) pod(m.data()[k]); }
  void flag(bool b) { pod(static_cast<std::uint8_t>(b)); }
  void rng(const std::mt19937_64& g) {
    std::ostringstream s;
    s << g;
    str(s.str());
  }
};

// Reads from the file's content in memory; every size is checked against what is left, so a bad
// length fails here (never a huge allocation or a read past the end).
struct Reader {
  std::string data;
  std::size_t at = 0;
  std::string path;
  [[noreturn]] void fail(const std::string& where) const {
    throw FileFormatError(path, where, "truncated or corrupt checkpoint");
  }
  void bytes(void* p, std::size_t n, const char* where) {
    if (n > data.size() - at) fail(where);
    std::memcpy(p, data.data() + at, n);
    at += n;
  }
  template <class T> void pod(T& x) { bytes(&x, sizeof(T), "field"); }
  template <class T> void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (n > (data.size() - at) / sizeof(T)) fail("array size");
    v.resize(n);
    bytes(v.data(), n * sizeof(T), "array");
  }
  void str(std::string& s) {
    std::uint64_t n = 0;
    pod(n);
    if (n > data.size() - at) fail("string size");
    s.assign(data.data() + at, n);
    at += n;
  }
  void mat(Mat3& m) { for (int k = 0; k < 9; ++k) pod(m.data()[k]); }
  void flag(bool& b) {
    std::uint8_t u = 0;
    pod(u);
    if (u > 1) fail("flag");
    b = u != 0;
  }
  void rng(std::mt19937_64& g) {
    std::string s;
    str(s);
    std::istringstream in(s);
    in >> g;
    if (!in) fail("random number generator state");
  }
  // Reads the file, checks the magic, the checksum and the version; returns the version.
  std::uint32_t open(const std::string& file) {
    path = file;
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError("--resume", file, "a readable checkpoint file");
    data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) throw InputError("--resume", file, "a readable checkpoint file (read error)");
    if (data.size() < 8 || !std::equal(data.begin(), data.begin() + 8, kCheckpointMagic))
      throw FileFormatError(file, "header", "not a munsat-run checkpoint");
    // trailer: the magic, then the crc32 of everything before it (uint32)
    constexpr std::size_t kTrailer = 8 + sizeof(std::uint32_t);
    if (data.size() < 8 + sizeof(std::uint32_t) + kTrailer ||
        !std::equal(kCheckpointMagic, kCheckpointMagic + 8, data.end() - kTrailer))
      throw FileFormatError(file, "trailer", "truncated checkpoint (no end marker)");
    std::uint32_t stored = 0;
    std::memcpy(&stored, data.data() + data.size() - sizeof(stored), sizeof(stored));
    const std::uint32_t actual = crc32_of(data.data(), data.size() - sizeof(stored));
    if (stored != actual)
      throw FileFormatError(file, "checksum",
                            fmt::format("crc32 {:08x} of the content, the file records {:08x}: the checkpoint is "
                                        "corrupted (resume from an earlier one or start again)",
                                        actual, stored));
    data.resize(data.size() - kTrailer);
    at = 8;
    std::uint32_t version = 0;
    pod(version);
    if (version != kCheckpointVersion)
      throw FileFormatError(file, "version", "unsupported checkpoint version " + std::to_string(version));
    return version;
  }
  bool at_end() const { return at == data.size(); }
};

// Per-pair history declared by the selected contact laws (a static checkpoint_fields(a, pairs);
// runtime/checkpoint.hpp), after the kernel's common arrays (pair_fields).
template <class A, class E>
void submodel_history_fields(A& a, E& e) {
  const auto part = [&](const auto& law) {
    using Part = std::decay_t<decltype(law)>;
    if constexpr (requires { Part::checkpoint_fields(a, e.pairs); }) Part::checkpoint_fields(a, e.pairs);
  };
  e.laws().normal.visit(part);
  e.laws().tangential.visit(part);
  e.laws().rolling.visit(part);
}

// The fields, in file order. P, Q, E, S, R are const when writing.
template <class A, class P> void particle_fields(A& a, P& p) {
  for (int d = 0; d < 3; ++d) { a.vec(p.s[d]); a.vec(p.v[d]); a.vec(p.w[d]); a.vec(p.sref[d]); }
  for (int d = 0; d < 4; ++d) a.vec(p.q[d]);
  a.vec(p.r); a.vec(p.m); a.vec(p.inv_m); a.vec(p.inv_I); a.vec(p.id);
}

template <class A, class Q> void pair_fields(A& a, Q& q) {
  a.vec(q.i); a.vec(q.j); a.vec(q.kn);
  for (int d = 0; d < 3; ++d) { a.vec(q.shift[d]); a.vec(q.fs[d]); a.vec(q.nprev[d]); }
  a.vec(q.touching); a.vec(q.bridge); a.vec(q.off); a.vec(q.ent);
}

template <class A, class E> void engine_fields(A& a, E& e) {
  if constexpr (std::is_const_v<E>) particle_fields(a, e.particles());
  else particle_fields(a, e.edit_particles());
  pair_fields(a, e.pairs);
  submodel_history_fields(a, e);
  a.mat(e.H); a.mat(e.L); a.mat(e.Href);
  a.pod(e.dt); a.pod(e.time); a.pod(e.step); a.pod(e.n_rebuilds);
  a.flag(e.need_build);
  a.pod(e.max_disp); a.pod(e.unbalanced); a.pod(e.par.tan_phi);
  a.pod(e.list_r_max); a.pod(e.list_skin);
  a.mat(e.sums.sigma); a.mat(e.sums.sigma_n); a.mat(e.sums.sigma_t);
  for (int k = 0; k < 3; ++k) a.pod(e.sums.stiff[k]);
  a.pod(e.sums.sum_fc); a.pod(e.sums.n_contacts);
}

template <class A, class S> void stage_fields(A& a, S& st) {
  a.pod(st.index); a.flag(st.started); a.pod(st.stage_step);
  for (int k = 0; k < 3; ++k) a.pod(st.eps[k]);
  a.pod(st.target_p); a.pod(st.lateral); a.pod(st.last_p_target);
  a.flag(st.finished_all);
}

template <class A, class R> void checkpoint_fields(A& a, R& r) {
  engine_fields(a, r.eng);
  stage_fields(a, r.st);
  a.rng(r.rng);
  a.pod(r.vtk_frame);
  a.vec(r.frame_times);
  a.pod(r.csv_bytes);  // output lengths at the checkpoint: a resume truncates the files to them
  a.pod(r.hdf5_rows);
}

// A directory path without "." / ".." components or a trailing separator.
std::filesystem::path normal_dir(const std::filesystem::path& p) {
  std::filesystem::path q = p.lexically_normal();
  if (!q.has_filename() && q != q.root_path()) q = q.parent_path();
  return q;
}

// The header after magic and version: what --resume needs before building the Runner.
template <class A, class H> void header_fields(A& a, H& h) {
  a.str(h.scene_text);
  a.str(h.base_dir);
  a.str(h.table_digest);
  a.pod(h.stage_index);
  a.flag(h.stage_started);
  a.flag(h.finished_all);
}

// Structural checks of a restored state (the checksum already matched: these catch a file written
// by another build or crafted by hand). Every index must be in range and every value finite before
// anything indexes with it.
class Verify {
 public:
  Verify(const std::string& path) : path_(path) {}
  [[noreturn]] void fail(const std::string& what, const std::string& problem) const {
    throw FileFormatError(path_, what, problem + " (an inconsistent checkpoint)");
  }
  template <class V> void size(const V& v, std::size_t n, const std::string& what) const {
    if (v.size() != n) fail(what, fmt::format("length {}, expected {}", v.size(), n));
  }
  void finite(const std::vector<double>& v, const std::string& what) const {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (!std::isfinite(v[k])) fail(fmt::format("{}[{}]", what, k), fmt::format("value {} is not finite", v[k]));
  }
  void positive(const std::vector<double>& v, const std::string& what) const {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (!(v[k] > 0.0)) fail(fmt::format("{}[{}]", what, k), fmt::format("value {} is not > 0", v[k]));
  }
  void finite(double x, const std::string& what, double lo = -HUGE_VAL) const {
    if (!std::isfinite(x) || x < lo) fail(what, fmt::format("value {} is not finite{}", x, lo > -HUGE_VAL ? fmt::format(" and >= {}", lo) : ""));
  }
  void finite(const Mat3& m, const std::string& what) const {
    if (!m.allFinite()) fail(what, "matrix entries are not finite");
  }
  template <class V> void flags(const V& v, const std::string& what) const {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (v[k] > 1) fail(fmt::format("{}[{}]", what, k), fmt::format("value {} (0 or 1 allowed)", int(v[k])));
  }

 private:
  std::string path_;
};

void verify_state(const Runner& r, const std::string& path) {
  const Verify v(path);
  const Engine& e = r.eng;
  const Particles& p = e.particles();
  const std::size_t n = p.r.size();
  if (n == 0) v.fail("particles", "none");
  static const char* axis[3] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d) {
    const std::string ax = axis[d];
    v.size(p.s[d], n, "positions." + ax);
    v.size(p.v[d], n, "velocities." + ax);
    v.size(p.w[d], n, "angular velocities." + ax);
    v.size(p.sref[d], n, "reference positions." + ax);
    v.finite(p.s[d], "positions." + ax);
    v.finite(p.v[d], "velocities." + ax);
    v.finite(p.w[d], "angular velocities." + ax);
    v.finite(p.sref[d], "reference positions." + ax);
  }
  for (int d = 0; d < 4; ++d) {
    v.size(p.q[d], n, "orientations");
    v.finite(p.q[d], "orientations");
  }
  v.size(p.m, n, "masses");
  v.size(p.inv_m, n, "inverse masses");
  v.size(p.inv_I, n, "inverse moments of inertia");
  v.size(p.id, n, "particle ids");
  v.positive(p.r, "radii");
  v.positive(p.m, "masses");
  v.positive(p.inv_m, "inverse masses");
  v.positive(p.inv_I, "inverse moments of inertia");
  v.finite(p.r, "radii");
  v.finite(p.m, "masses");
  std::vector<std::uint8_t> seen(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t id = p.id[k];
    if (id < 0 || id >= static_cast<std::int64_t>(n) || seen[static_cast<std::size_t>(id)])
      v.fail(fmt::format("particle ids[{}]", k), fmt::format("id {} is out of range or repeated ({} particles)", id, n));
    seen[static_cast<std::size_t>(id)] = 1;
  }
  const Pairs& q = e.pairs;
  const std::size_t np = q.i.size();
  v.size(q.j, np, "pairs.j");
  v.size(q.kn, np, "pairs.kn");
  v.size(q.touching, np, "pairs.touching");
  v.size(q.bridge, np, "pairs.bridge");
  for (int d = 0; d < 3; ++d) {
    v.size(q.shift[d], np, "pairs.shift");
    v.size(q.fs[d], np, "pairs.shear_force");
    v.size(q.nprev[d], np, "pairs.previous_normal");
    v.finite(q.fs[d], "pairs.shear_force");
    v.finite(q.nprev[d], "pairs.previous_normal");
    if (e.rolling()) {  // the rolling law's history
      v.size(q.rolling[d], np, "pairs.rolling_moment");
      v.finite(q.rolling[d], "pairs.rolling_moment");
    }
    for (std::size_t k = 0; k < np; ++k)
      if (!(std::abs(q.shift[d][k]) <= 127.0) || q.shift[d][k] != std::round(q.shift[d][k]))
        v.fail(fmt::format("pairs.shift[{}]", k), fmt::format("value {} is not a small integer", q.shift[d][k]));
  }
  v.finite(q.kn, "pairs.kn");
  v.flags(q.touching, "pairs.touching");
  v.flags(q.bridge, "pairs.bridge");
  for (std::size_t k = 0; k < np; ++k) {
    const auto i = q.i[k], j = q.j[k];
    if (i < 0 || j < 0 || static_cast<std::size_t>(i) >= n || static_cast<std::size_t>(j) >= n || i == j)
      v.fail(fmt::format("pairs[{}]", k), fmt::format("particle indices ({}, {}) outside [0, {}) or equal", i, j, n));
    if (k > 0 && i < q.i[k - 1]) v.fail(fmt::format("pairs[{}]", k), "pairs not sorted by their first particle");
  }
  v.finite(e.H, "cell matrix H");
  if (!(std::abs(e.H.determinant()) > 0.0)) v.fail("cell matrix H", "singular (zero volume)");
  v.finite(e.L, "velocity gradient L");
  v.finite(e.Href, "reference cell matrix");
  if (!(e.dt > 0.0) || !std::isfinite(e.dt)) v.fail("time step", fmt::format("value {} is not > 0", e.dt));
  v.finite(e.time, "time", 0.0);
  if (e.step < 0 || e.n_rebuilds < 0) v.fail("step", fmt::format("step {} or list builds {} < 0", e.step, e.n_rebuilds));
  v.finite(e.max_disp, "max displacement", 0.0);
  v.finite(e.unbalanced, "unbalanced force", 0.0);
  v.finite(e.par.tan_phi, "friction coefficient", 0.0);
  v.finite(e.list_r_max, "list radius", 0.0);
  v.finite(e.list_skin, "list skin", 0.0);
  v.finite(e.sums.sigma, "stress");
  v.finite(e.sums.sigma_n, "stress");
  v.finite(e.sums.sigma_t, "stress");
  const StageState& st = r.st;
  const auto stages = static_cast<std::int32_t>(r.sc.stages.size());
  if (st.index < 0 || st.index > stages || (st.index == stages && !st.finished_all))
    v.fail("stage index", fmt::format("{} outside the scene's {} stages", st.index, stages));
  if (st.stage_step < 0) v.fail("stage step", fmt::format("{} < 0", st.stage_step));
  for (int k = 0; k < 3; ++k) v.finite(st.eps[k], "stage strain");
  v.finite(st.target_p, "servo target");
  v.finite(st.lateral, "lateral stress");
  v.finite(st.last_p_target, "servo target");
  if (r.vtk_frame < 0 || r.frame_times.size() != static_cast<std::size_t>(r.vtk_frame))
    v.fail("VTK frames", fmt::format("{} frames with {} times", r.vtk_frame, r.frame_times.size()));
  v.finite(r.frame_times, "VTK frame times");
}

}  // namespace

void write_checkpoint(const Runner& r, const std::string& path) {
  if (path.empty()) return;
  Writer w;
  w.bytes(kCheckpointMagic, 8);
  w.pod(static_cast<std::uint32_t>(kCheckpointVersion));
  CheckpointHeader h;
  h.scene_text = r.sc.text;
  // Relative to the checkpoint's directory: the same bytes wherever a run directory (with its
  // checkpoint in it) lies, and a moved run directory still resumes.
  namespace fs = std::filesystem;
  const fs::path rel = normal_dir(r.base_dir).lexically_relative(normal_dir(fs::absolute(path).parent_path()));
  h.base_dir = rel.empty() ? r.base_dir : rel.string();
  h.table_digest = r.table_digest();
  h.stage_index = r.st.index;
  h.stage_started = r.st.started;
  h.finished_all = r.st.finished_all;
  header_fields(w, h);
  checkpoint_fields(w, r);
  w.bytes(kCheckpointMagic, 8);
  w.pod(crc32_of(w.o.data(), w.o.size()));
  write_file_atomically(path, w.o);  // IoError naming the file and the system error
}

CheckpointHeader read_checkpoint_header(const std::string& path) {
  Reader rd;
  rd.open(path);
  CheckpointHeader h;
  header_fields(rd, h);
  namespace fs = std::filesystem;
  h.base_dir = normal_dir(fs::absolute(path).parent_path() / h.base_dir).string();
  return h;
}

void read_checkpoint(Runner& r, const std::string& path) {
  Reader rd;
  rd.open(path);
  CheckpointHeader h;
  header_fields(rd, h);
  checkpoint_fields(rd, r);
  if (!rd.at_end()) throw FileFormatError(path, "trailer", "unexpected bytes after the last field");
  verify_state(r, path);
  // what the fields imply: no forces yet, the pair indices, the friction of the running stage
  Engine& e = r.eng;
  Particles& p = e.edit_particles();
  const std::size_t n = p.size();
  for (int d = 0; d < 3; ++d) { p.f[d].assign(n, 0.0); p.t[d].assign(n, 0.0); }
  e.pairs.out.assign(e.pairs.size(), Pairs::Out{});
  e.index_pairs();
  e.invalidate_kinematics();
  e.list_r_min = e.r_min();  // the radii do not change between list builds
  e.set_friction(e.par.tan_phi);
}

}  // namespace munsat::runtime
