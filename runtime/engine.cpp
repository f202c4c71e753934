#include "runtime/engine.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "runtime/integrator.hpp"
#include "runtime/simd_level.hpp"

namespace munsat::runtime {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

void Particles::resize(std::size_t n) {
  for (auto* a : {&s, &v, &w, &f, &t, &sref})
    for (auto& c : *a) c.resize(n, 0.0);
  for (auto& c : q) c.resize(n, 0.0);
  r.resize(n); m.resize(n); inv_m.resize(n); inv_I.resize(n); id.resize(n);
}

void Particles::add(const Vec3& s_, double radius, double density, std::int64_t ident) {
  const std::size_t k = size();
  resize(k + 1);
  for (int d = 0; d < 3; ++d) s[d][k] = s_[d];
  q[0][k] = 1.0;
  r[k] = radius;
  m[k] = 4.0 / 3.0 * kPi * radius * radius * radius * density;
  inv_m[k] = 1.0 / m[k];
  inv_I[k] = 1.0 / (0.4 * m[k] * radius * radius);
  id[k] = ident;
}

void Pairs::resize(std::size_t n) {
  i.resize(n); j.resize(n); kn.resize(n);
  for (auto* a : {&shift, &fs, &nprev})
    for (auto& x : *a) x.resize(n, 0.0);
  touching.resize(n, 0); bridge.resize(n, 0);
  out.resize(n);
}

void Engine::set_params(const EngineParams& ep) {
  par = ep;
  MaterialValues m = ep.contact.values;
  m.set("young", ep.young);
  m.set("stiffness_ratio", ep.stiffness_ratio);
  laws_.configure(ep.contact, m);
  set_friction(ep.tan_phi);
}

void Engine::set_friction(double tan_phi) {
  par.tan_phi = tan_phi;
  laws_.tangential.for_each([&](auto& law) { law.tan_phi = tan_phi; });
}

void Engine::set_friction_deg(double deg) { set_friction(std::tan(deg * kPi / 180.0)); }

bool Engine::rolling() const {
  bool active = false;
  laws_.rolling.visit([&](const auto& law) { active = std::decay_t<decltype(law)>::active; });
  return active;
}

void Engine::attach_capillary(const munsat::SceneLookup* lookup) {
  wet = true;
  capillary_.lookup = lookup;
  capillary_.form_on_contact = true;
  pairs.size_wet();
}

void Engine::set_capillary_range(double range_m) {
  if (interaction_gap() < range_m) {
    capillary_range_ = range_m;
    need_build = true;
  }
}

double Engine::r_max() const {
  return p_.size() ? *std::max_element(p_.r.begin(), p_.r.end()) : 0.0;
}
double Engine::r_min() const {
  return p_.size() ? *std::min_element(p_.r.begin(), p_.r.end()) : 0.0;
}
double Engine::r_mean() const {
  if (!p_.size()) return 0.0;
  return std::accumulate(p_.r.begin(), p_.r.end(), 0.0) / static_cast<double>(p_.size());
}

double Engine::critical_dt() const {
  if (!p_.size()) return 0.0;
  const double mmin = *std::min_element(p_.m.begin(), p_.m.end());
  const double rm = r_max();
  double knmax = 0.0, ktmax = 0.0, krmax = 0.0;
  laws_.normal.visit([&](const auto& law) { knmax = law.critical_stiffness(rm); });
  laws_.tangential.visit([&](const auto& law) { ktmax = law.critical_stiffness(knmax); });
  laws_.rolling.visit([&](const auto& law) { krmax = law.critical_stiffness(knmax, 0.5 * rm); });
  double t = std::sqrt(mmin / knmax);
  if (ktmax > 0.0) t = std::min(t, std::sqrt(mmin / (3.5 * ktmax)));
  if (krmax > 0.0) {
    // the smallest moment of inertia; a rolling spring on a sphere whose neighbour is held
    double imin = 1e300;
    for (std::size_t k = 0; k < p_.size(); ++k) imin = std::min(imin, 0.4 * p_.m[k] * p_.r[k] * p_.r[k]);
    t = std::min(t, std::sqrt(imin / krmax));
  }
  return t;
}

void Engine::update_dt() { dt = par.dt_fixed > 0.0 ? par.dt_fixed : par.dt_fraction * critical_dt(); }

ListBuild Engine::list_build(bool full_range) const {
  ListBuild b;
  b.gap = full_range ? interaction_gap() : par.gap;
  b.bridge_gap = interaction_gap();
  b.skin = list_skin;
  b.r_max = list_r_max;
  b.wet = wet;
  b.rolling = rolling();
  return b;
}

bool Engine::list_invalid() const { return need_build || munsat::runtime::list_invalid(H, Href, max_disp, list_build()); }

void Engine::build_list(bool full_range) {
  write_back();
  forces_.materialize(p_, pairs);
  forces_.forces_at = ForcesAt::kParticles;
  list_r_max = r_max();
  list_skin = skin();
  list_r_min = r_min();
  build_pairs(p_, pairs, H, list_build(full_range), laws_);
  Href = H;
  max_disp = 0.0;
  kin_.valid = false;
  need_build = false;
  ++n_rebuilds;
}

void Engine::index_pairs() {
  munsat::runtime::index_pairs(p_.size(), pairs);
  if (rolling() && pairs.rolling[0].size() != pairs.size()) pairs.size_rolling();
}

const char* Engine::simd_variant() {
  switch (simd_level()) {
    case 2: return "AVX2";
    case 1: return "SSE4.2";
    default: return "baseline (SSE2 on x86-64)";
  }
}

void Engine::compute_forces() {
  threads_.before_step(p_.size());
  if (dt <= 0.0) update_dt();
  if (list_invalid()) build_list();
  if (wet && pairs.capillary.size() != pairs.size())
    throw std::logic_error("wet pair state not sized (WetCoupling::attach)");
  forces_.particle_forces = want_particle_forces;
  forces_.pair_forces = want_pair_forces;
  forces_.run(laws_, wet ? &capillary_ : nullptr, want_sums, p_, pairs, CellMotion{H, L, dt}, kin_, sums, unbalanced);
}

void Engine::integrate() {
  max_disp = Integrator::step(p_, pairs, forces_, H, L, dt, par.damping, par.orientations, kin_);
  time += dt;
  ++step;
}

void Engine::write_back() const {
  if (!kin_.ahead) return;
  const std::size_t n = p_.size();
  const PackedPosition* __restrict KP = kin_.pos.data();
  const PackedVelocity* __restrict KV = kin_.vel.data();
#pragma omp parallel for schedule(static) if (n > 100000)
  for (std::size_t k = 0; k < n; ++k) {
    p_.s[0][k] = KP[k].sx; p_.s[1][k] = KP[k].sy; p_.s[2][k] = KP[k].sz;
    p_.v[0][k] = KV[k].vx; p_.v[1][k] = KV[k].vy; p_.v[2][k] = KV[k].vz;
    p_.w[0][k] = KV[k].wx; p_.w[1][k] = KV[k].wy; p_.w[2][k] = KV[k].wz;
  }
  kin_.ahead = false;
}

double Engine::kinetic_energy() const {
  write_back();
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    double v2 = 0, w2 = 0;
    for (int d = 0; d < 3; ++d) { v2 += p_.v[d][i] * p_.v[d][i]; w2 += p_.w[d][i] * p_.w[d][i]; }
    e += 0.5 * p_.m[i] * v2 + 0.5 * w2 / p_.inv_I[i];
  }
  return e;
}

double Engine::porosity() const {
  double vs = 0.0;
  for (double r : p_.r) vs += 4.0 / 3.0 * kPi * r * r * r;
  return 1.0 - vs / volume();
}

void Engine::coordination(double& z, double& z_mech, std::int64_t& n_contacts,
                          std::int64_t& n_rattlers) const {
  const std::size_t n = p_.size();
  std::vector<int> cnt(n, 0);
  n_contacts = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (pairs.touching[k]) { ++cnt[pairs.i[k]]; ++cnt[pairs.j[k]]; ++n_contacts; }
  z = n ? 2.0 * static_cast<double>(n_contacts) / static_cast<double>(n) : 0.0;
  // Remove rattlers (< 2 contacts) until every sphere left has 2 or more: a sphere removed takes
  // its contacts with it, which may make a neighbour a rattler in turn. The spheres left do not
  // depend on the order of removal (the largest set in which each keeps >= 2 contacts), so a work
  // list visits each sphere and contact once.
  std::vector<char> gone(n, 0);
  std::vector<std::size_t> work;
  for (std::size_t i = 0; i < n; ++i)
    if (cnt[i] < 2) { gone[i] = 1; work.push_back(i); }
  std::int64_t nc = n_contacts;
  while (!work.empty()) {
    const std::size_t i = work.back();
    work.pop_back();
    for (std::int32_t e = pairs.off[i]; e < pairs.off[i + 1]; ++e) {
      const std::int32_t k = pairs.ent[e] >> 1;
      if (!pairs.touching[k]) continue;
      const auto o = static_cast<std::size_t>((pairs.ent[e] & 1) ? pairs.i[k] : pairs.j[k]);
      if (cnt[o] < 0) continue;  // a contact already taken away with o
      --nc;
      if (--cnt[o] < 2 && !gone[o]) { gone[o] = 1; work.push_back(o); }
    }
    cnt[i] = -1;  // its contacts are gone
  }
  n_rattlers = std::count(gone.begin(), gone.end(), 1);
  const std::int64_t nm = static_cast<std::int64_t>(n) - n_rattlers;
  z_mech = nm > 0 ? 2.0 * static_cast<double>(nc) / static_cast<double>(nm) : 0.0;
}

}  // namespace munsat::runtime
