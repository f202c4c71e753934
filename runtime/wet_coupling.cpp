#include "runtime/wet_coupling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <vector>

#include "common/bridge_closed_forms.hpp"
#include "common/input_error.hpp"

namespace munsat::runtime {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRhoWater = 1000.0;  // kg/m3, for the gravimetric water content
constexpr int kMeasureChunks = 64;    // fixed: sums independent of the thread count

// Re-labels a lookup error with the scene key the user has to change.
[[noreturn]] void rethrow_scene(const InputError& e, const std::string& table, const std::string& uc_key) {
  const std::string& k = e.key();
  std::string key = "material.table";
  if (k == "theta_deg") key = "material.contact_angle";
  else if (k.rfind("ustar", 0) == 0 || k == "capillary_pressure") key = uc_key;
  else if (k.rfind("r range", 0) == 0 || k == "r" || k == "radius range") key = "particles.radius_min/radius_max";
  else if (k == "surface_tension") key = "material.surface_tension";
  throw InputError(key, e.value(), e.allowed() + " (capillary table " + table + ")");
}

Mat3 axial(const Vec3& n, double a, double b) {
  const Mat3 nn = n * n.transpose();
  return a * nn + b * (Mat3::Identity() - nn);
}
}  // namespace

std::atomic<int>& WetCoupling::lookups_loaded() {
  static std::atomic<int> c{0};
  return c;
}

Vec3 branch_vector(const Engine& eng, std::size_t k) {
  const auto& P = eng.pairs;
  const auto& s = eng.particles().s;
  const int i = P.i[k], j = P.j[k];
  const Vec3 ds(s[0][j] - s[0][i] + P.shift[0][k], s[1][j] - s[1][i] + P.shift[1][k], s[2][j] - s[2][i] + P.shift[2][k]);
  return eng.H * ds;
}

WetCoupling::WetCoupling(const std::string& table, double surface_tension, double contact_angle_deg,
                         double radius_min, double radius_max, double u_c, const std::string& uc_key)
    : table_(table) {
  if (!(u_c > 0.0) || !std::isfinite(u_c)) throw InputError(uc_key, fmt::format("{}", u_c), "> 0 (Pa)");
  std::error_code ec;
  if (table.empty() || !std::filesystem::is_regular_file(table, ec))
    throw InputError("material.table", "\"" + table + "\"",
                     "an existing capillary table file (munsat-tablegen generate --spec tables/water_glass.toml --out FILE)");
  SceneLookup::Scene s;
  s.surface_tension = surface_tension;
  s.theta_deg = contact_angle_deg;
  s.capillary_pressure = u_c;
  s.radius_min = radius_min;
  s.radius_max = radius_max;
  try {
    lookup_ = std::make_unique<SceneLookup>(table, s);
  } catch (const InputError& e) {
    rethrow_scene(e, table, uc_key);
  }
  ++lookups_loaded();
  const TableSlice& sl = lookup_->slice();
  if (sl.certified())
    fmt::print("capillary table {}: certified error of the scene's slice: {}\n", table, certificate_text(sl.certified_error()));
  else
    fmt::print("capillary table {}: no certificate (generated with --no-certificate or by an older munsat-tablegen)\n", table);
}

void WetCoupling::update_range(Engine& eng) {
  // d_rupt = d*_rupt(u*, r) R2 with R2 <= radius_max; the slice's nodes bracket the scene's u*
  // and r (interpolation stencils included), so their largest d*_rupt times radius_max bounds
  // every pair's rupture distance; +1 % for the interpolant between nodes.
  const TableSlice& sl = lookup_->slice();
  double dmax = 0.0;
  for (std::size_t iu = 0; iu < sl.ustar().size(); ++iu)
    for (std::size_t ir = 0; ir < sl.r().size(); ++ir) dmax = std::max(dmax, sl.rupture_gap(iu, ir));
  max_rupture_m_ = 1.01 * dmax * lookup_->scene().radius_max;
  eng.set_capillary_range(max_rupture_m_);
}

void WetCoupling::attach(Engine& eng) {
  eng.attach_capillary(lookup_.get());
  update_range(eng);
}

void WetCoupling::set_capillary_pressure(Engine& eng, double u_c, const std::string& uc_key) {
  if (!(u_c > 0.0) || !std::isfinite(u_c)) throw InputError(uc_key, fmt::format("{}", u_c), "> 0 (Pa)");
  try {
    lookup_->set_capillary_pressure(u_c);
  } catch (const InputError& e) {
    rethrow_scene(e, table_, uc_key);
  }
  eng.attach_capillary(lookup_.get());
  auto& P = eng.pairs;
  const std::vector<double>& r = eng.particles().r;
  for (std::size_t k = 0; k < P.size(); ++k) {
    if (!P.bridge[k]) continue;
    const double gap = branch_vector(eng, k).norm() - r[P.i[k]] - r[P.j[k]];
    P.set_bridge(k, lookup_->pair(r[P.i[k]], r[P.j[k]]));
    if (P.capillary.bridge[k].ruptured(gap)) P.clear_bridge(k);  // drying: beyond the new rupture distance
  }
  update_range(eng);
}

void WetCoupling::check_capillary_pressure(double u_c, const std::string& uc_key) {
  if (!(u_c > 0.0) || !std::isfinite(u_c)) throw InputError(uc_key, fmt::format("{}", u_c), "> 0 (Pa)");
  const double in_force = capillary_pressure();
  try {
    lookup_->set_capillary_pressure(u_c);
  } catch (const InputError& e) {
    rethrow_scene(e, table_, uc_key);
  }
  lookup_->set_capillary_pressure(in_force);
}

std::int64_t WetCoupling::form_distant(Engine& eng) {
  eng.build_list(/*full_range=*/true);  // every pair within the capillary range, bridge or not
  auto& P = eng.pairs;
  P.size_wet();
  const std::vector<double>& r = eng.particles().r;
  std::int64_t formed = 0;
  for (std::size_t k = 0; k < P.size(); ++k) {
    if (P.bridge[k]) continue;
    const double ri = r[P.i[k]], rj = r[P.j[k]];
    const double gap = branch_vector(eng, k).norm() - ri - rj;
    PairBridge b = lookup_->pair(ri, rj);
    if (b.ruptured(gap)) continue;
    P.set_bridge(k, std::move(b));
    ++formed;
  }
  return formed;
}

void WetCoupling::restore_bridges(Engine& eng) {
  auto& P = eng.pairs;
  P.size_wet();
  const std::vector<double>& r = eng.particles().r;
  for (std::size_t k = 0; k < P.size(); ++k)
    if (P.bridge[k]) P.set_bridge(k, lookup_->pair(r[P.i[k]], r[P.j[k]]));
}

WetMeasure WetCoupling::measure(const Engine& eng) const {
  WetMeasure m;
  const auto& S = lookup_->scene();
  const double u_c = S.capillary_pressure, gamma = S.surface_tension;
  const double th = S.theta_deg * kPi / 180.0;
  m.u_c = u_c;
  const auto& P = eng.pairs;
  const std::size_t np = P.size();
  // the spheres' arrays written back here, once, before the threads read them (branch_vector)
  const std::vector<double>& r = eng.particles().r;
  struct Acc {
    Mat3 eq5 = Mat3::Zero(), eq5b = Mat3::Zero(), vw = Mat3::Zero(), ssw = Mat3::Zero(), saw = Mat3::Zero(),
         gam = Mat3::Zero(), sswc = Mat3::Zero(), gamc = Mat3::Zero();
    double vol = 0.0;
    std::int64_t n = 0;
  };
  std::vector<Acc> acc(kMeasureChunks);
#pragma omp parallel for schedule(dynamic, 1) if (np > 20000)
  for (int c = 0; c < kMeasureChunks; ++c) {
    Acc& a = acc[static_cast<std::size_t>(c)];
    const std::size_t k0 = np * c / kMeasureChunks, k1 = np * (c + 1) / kMeasureChunks;
    for (std::size_t k = k0; k < k1; ++k) {
      if (!P.bridge[k] || k >= P.capillary.size()) continue;
      const PairBridge& b = P.capillary.bridge[k];
      const Vec3 l = branch_vector(eng, k);
      const double d = l.norm();
      const double ri = r[P.i[k]], rj = r[P.j[k]];
      const double gap = d - ri - rj;
      if (b.ruptured(gap)) continue;  // breaks at the next force pass
      const Vec3 n = l / d;
      double F = 0.0, V = 0.0;
      b.force_volume(gap, F, V);
      const BridgeProperties pr = b.properties(gap);
      const double R2 = b.larger_radius_m(), R2_2 = R2 * R2, R2_3 = R2_2 * R2;
      const double lb = ri + rj + std::max(gap, 0.0);
      const Mat3 nn = n * n.transpose();
      a.eq5 -= F * d * nn;
      a.eq5b -= F * lb * nn;
      a.vw += R2_3 * axial(n, pr.mu_Vw.axial, pr.mu_Vw.transverse);
      a.ssw += R2_3 * axial(n, pr.mu_Ssw.axial, pr.mu_Ssw.transverse);
      a.saw += R2_2 * axial(n, pr.mu_Saw.axial, pr.mu_Saw.transverse);
      a.gam += R2_2 * axial(n, pr.mu_Gamma.axial, pr.mu_Gamma.transverse);
      // the closed forms of mu_Ssw and mu_Gamma from the interpolated filling angles
      const ClosedFormTensors closed =
          closed_form_tensors(1.0 / pr.r, pr.delta1_deg * kPi / 180.0, pr.delta2_deg * kPi / 180.0, th);
      a.sswc += R2_3 * axial(n, closed.mu_Ssw.axial, closed.mu_Ssw.transverse);
      a.gamc += R2_2 * axial(n, closed.mu_Gamma.axial, closed.mu_Gamma.transverse);
      a.vol += V;
      ++a.n;
    }
  }
  Acc t;
  for (const Acc& a : acc) {
    t.eq5 += a.eq5; t.eq5b += a.eq5b; t.vw += a.vw; t.ssw += a.ssw; t.saw += a.saw; t.gam += a.gam;
    t.sswc += a.sswc; t.gamc += a.gamc; t.vol += a.vol; t.n += a.n;
  }
  const double V = eng.volume(), iv = 1.0 / V;
  double vs = 0.0;
  for (double rk : r) vs += 4.0 / 3.0 * kPi * rk * rk * rk;
  m.n_bridges = t.n;
  m.water_volume = t.vol;
  m.void_volume = V - vs;
  m.S_r = m.void_volume > 0 ? t.vol / m.void_volume : 0.0;
  m.water_content = vs > 0 ? kRhoWater * t.vol / (eng.par.density * vs) : 0.0;
  m.sigma_cap = iv * t.eq5;
  m.sigma_cap_bridge = iv * t.eq5b;
  m.c_Vw = -iv * u_c * t.vw;
  m.c_Ssw = -iv * u_c * t.ssw;
  m.c_Saw = -iv * gamma * t.saw;
  m.c_Gamma = -iv * gamma * t.gam;
  m.sigma_cap_eq4 = m.c_Vw + m.c_Ssw + m.c_Saw + m.c_Gamma;
  m.sigma_cap_eq4_closed = m.c_Vw - iv * u_c * t.sswc + m.c_Saw - iv * gamma * t.gamc;
  const double nb = m.sigma_cap_bridge.norm(), n5 = m.sigma_cap.norm();
  m.rel_eq4_eq5 = nb > 0 ? (m.sigma_cap_eq4 - m.sigma_cap_bridge).norm() / nb : 0.0;
  m.rel_eq4c_eq5 = nb > 0 ? (m.sigma_cap_eq4_closed - m.sigma_cap_bridge).norm() / nb : 0.0;
  m.rel_overlap = n5 > 0 ? (m.sigma_cap - m.sigma_cap_bridge).norm() / n5 : 0.0;
  m.check_flag = m.rel_eq4_eq5 > check_tolerance;
  m.sigma_total = eng.sums.sigma + m.sigma_cap;
  m.bishop = -u_c * m.S_r * Mat3::Identity();
  return m;
}

}  // namespace munsat::runtime
