#include "runtime/checkpoint.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "common/input_error.hpp"
#include "runtime/runner.hpp"

namespace munsat::runtime {

namespace {

struct Writer {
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
  void flag(bool b) { pod(static_cast<std::uint8_t>(b)); }
  void rng(const std::mt19937_64& g) {
    std::ostringstream s;
    s << g;
    str(s.str());
  }
};

struct Reader {
  std::ifstream i;
  std::string path;
  [[noreturn]] void fail(const std::string& where) const {
    throw FileFormatError(path, where, "truncated or corrupt checkpoint");
  }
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
  void flag(bool& b) {
    std::uint8_t u = 0;
    pod(u);
    b = u != 0;
  }
  void rng(std::mt19937_64& g) {
    std::string s;
    str(s);
    std::istringstream in(s);
    in >> g;
    if (!in) fail("random number generator state");
  }
  // opens path and checks the magic; returns the version
  std::uint32_t open(const std::string& file) {
    path = file;
    i.open(file, std::ios::binary);
    if (!i) throw InputError("--resume", file, "a readable checkpoint file");
    if (!magic()) throw FileFormatError(file, "header", "not a munsat-run checkpoint");
    std::uint32_t version = 0;
    pod(version);
    return version;
  }
  bool magic() {
    char m[8];
    i.read(m, 8);
    return i && std::equal(m, m + 8, kCheckpointMagic);
  }
};

// Per-pair history declared by the contact model's parts (runtime/checkpoint.hpp).
template <class Model, class A, class P>
void submodel_history_fields(A& a, P& pairs) {
  const auto part = [&]<class Part>() {
    if constexpr (requires { Part::checkpoint_fields(a, pairs); }) Part::checkpoint_fields(a, pairs);
  };
  part.template operator()<typename Model::normal_type>();
  part.template operator()<typename Model::tangential_type>();
  part.template operator()<typename Model::capillary_type>();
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
  particle_fields(a, e.p);
  pair_fields(a, e.pairs);
  submodel_history_fields<std::remove_cvref_t<decltype(e.model)>>(a, e.pairs);
  a.mat(e.H); a.mat(e.L); a.mat(e.Href);
  a.pod(e.dt); a.pod(e.time); a.pod(e.step); a.pod(e.n_rebuilds);
  a.flag(e.need_build);
  a.pod(e.max_disp); a.pod(e.unbalanced); a.pod(e.par.tan_phi);
  a.pod(e.rmax_cache_); a.pod(e.skin_cache_);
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
}

}  // namespace

void write_checkpoint(const Runner& r, const std::string& path) {
  if (path.empty()) return;
  const std::string tmp = path + ".tmp";
  {
    Writer w;
    w.o.open(tmp, std::ios::binary | std::ios::trunc);
    if (!w.o) throw InputError("output.checkpoint", path, "a writable path");
    w.o.write(kCheckpointMagic, 8);
    w.pod(static_cast<std::uint32_t>(kCheckpointVersion));
    w.str(r.sc.text);
    checkpoint_fields(w, r);
    w.o.write(kCheckpointMagic, 8);
    w.o.flush();
    if (!w.o) throw InputError("output.checkpoint", path, "a writable path (write failed)");
  }
  std::filesystem::rename(tmp, path);
}

std::string checkpoint_scene_text(const std::string& path) {
  Reader rd;
  rd.open(path);
  std::string text;
  rd.str(text);
  return text;
}

void read_checkpoint(Runner& r, const std::string& path) {
  Reader rd;
  const std::uint32_t version = rd.open(path);
  if (version != kCheckpointVersion)
    throw FileFormatError(path, "version", "unsupported checkpoint version " + std::to_string(version));
  std::string text;
  rd.str(text);
  checkpoint_fields(rd, r);
  if (!rd.magic()) throw FileFormatError(path, "trailer", "truncated checkpoint");
  // what the fields imply: no forces yet, the pair indices, the friction of the running stage
  Engine& e = r.eng;
  const std::size_t n = e.p.size();
  for (int d = 0; d < 3; ++d) { e.p.f[d].assign(n, 0.0); e.p.t[d].assign(n, 0.0); }
  e.pairs.out.assign(e.pairs.size(), Pairs::Out{});
  e.index_pairs();
  e.invalidate_kinematics();
  e.model.tangential.tan_phi = e.par.tan_phi;
}

}  // namespace munsat::runtime
