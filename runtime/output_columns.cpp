#include "runtime/output_columns.hpp"

#include <fmt/format.h>

namespace munsat::runtime {

namespace {
using F = OutputColumn::Format;
using Get = std::function<double(const Measure&)>;
const char* const kComponents[9] = {"11", "12", "13", "21", "22", "23", "31", "32", "33"};

double p_of(const Mat3& s) { double p = 0, q = 0; p_q(s, p, q); return p; }
double q_of(const Mat3& s) { double p = 0, q = 0; p_q(s, p, q); return q; }

struct Builder {
  std::vector<OutputColumn> c;
  bool wet = false;
  void add(std::string name, std::string unit, std::string meaning, F format, Get value, std::string family = "") {
    c.push_back(OutputColumn{std::move(name), std::move(unit), std::move(meaning), format, wet, std::move(value),
                             std::move(family)});
  }
  void real(std::string name, std::string unit, std::string meaning, Get value) {
    add(std::move(name), std::move(unit), std::move(meaning), wet ? F::real12 : F::real, std::move(value));
  }
  // p and q (Eqs. 8-9, axis 1 = x) of a stress tensor
  void p_and_q(const std::string& stem, const std::string& what, const std::function<const Mat3&(const Measure&)>& t) {
    real("p_" + stem + "_Pa", "Pa", "mean stress p (Eq. 8) of " + what, [t](const Measure& m) { return p_of(t(m)); });
    real("q_" + stem + "_Pa", "Pa", "deviator q (Eq. 9) of " + what, [t](const Measure& m) { return q_of(t(m)); });
  }
  // the nine components AB = 11 ... 33 (row-major) of a stress tensor
  void tensor(const std::string& stem, const std::string& what, const std::function<const Mat3&(const Measure&)>& t) {
    for (int k = 0; k < 9; ++k)
      add(stem + kComponents[k] + "_Pa", "Pa", what + ", component AB (row-major)", wet ? F::real12 : F::real,
          [t, k](const Measure& m) { return t(m)(k / 3, k % 3); }, stem);
  }
};

std::vector<OutputColumn> make_columns() {
  Builder b;
  b.add("step", "-", "global step number", F::integer, [](const Measure& m) { return static_cast<double>(m.step); });
  b.real("time_s", "s", "simulated time", [](const Measure& m) { return m.time; });
  b.add("stage", "-", "stage index in the scene file's [[stage]] array", F::integer,
        [](const Measure& m) { return static_cast<double>(m.stage); });
  b.add("stage_type", "-", "stage type (\"end\" after the last stage); CSV only", F::text, nullptr);
  for (int k = 0; k < 3; ++k)
    b.real(fmt::format("eps{}", k + 1), "-", fmt::format("strain of axis {} in the current stage, compression positive", k + 1),
           [k](const Measure& m) { return m.eps[k]; });
  b.real("eps_norm", "-", "strain norm of Eq. 7 in the current stage", [](const Measure& m) { return m.eps_norm; });
  b.real("eps_v", "-", "volumetric strain eps1 + eps2 + eps3 in the current stage", [](const Measure& m) { return m.eps_v; });
  b.real("p_cont_Pa", "Pa", "mean stress p (Eq. 8) of the contact stress sigma_cont (Eq. 3), compression positive",
         [](const Measure& m) { return m.p; });
  b.real("q_cont_Pa", "Pa", "deviator q (Eq. 9) of sigma_cont", [](const Measure& m) { return m.q; });
  b.real("p_cont_normal_Pa", "Pa", "p of the normal-force part of sigma_cont", [](const Measure& m) { return m.p_n; });
  b.real("q_cont_normal_Pa", "Pa", "q of the normal-force part of sigma_cont", [](const Measure& m) { return m.q_n; });
  b.real("p_cont_shear_Pa", "Pa", "p of the shear-force part of sigma_cont", [](const Measure& m) { return m.p_t; });
  b.real("q_cont_shear_Pa", "Pa", "q of the shear-force part of sigma_cont", [](const Measure& m) { return m.q_t; });
  b.tensor("s", "sigma_cont (Eq. 3)", [](const Measure& m) -> const Mat3& { return m.sigma; });
  b.real("porosity", "-", "void volume / cell volume (solids 4/3 pi R^3)", [](const Measure& m) { return m.porosity; });
  b.real("volume_m3", "m3", "cell volume, the absolute value of det H", [](const Measure& m) { return m.volume; });
  b.real("coordination", "-", "2 contacts / spheres", [](const Measure& m) { return m.z; });
  b.real("coordination_mech", "-", "mechanical coordination: without rattlers (spheres with fewer than 2 contacts)",
         [](const Measure& m) { return m.z_mech; });
  b.real("coordination_near", "-",
         "2 near pairs / spheres: pairs closer than (1 + output.near_range) (R_i + R_j), touching or not, rattlers included; NaN unless output.near_range is set",
         [](const Measure& m) { return m.z_near; });
  b.add("n_contacts", "-", "contacts (overlapping pairs)", F::integer,
        [](const Measure& m) { return static_cast<double>(m.n_contacts); });
  b.add("n_rattlers", "-", "spheres with fewer than 2 contacts", F::integer,
        [](const Measure& m) { return static_cast<double>(m.n_rattlers); });
  b.real("unbalanced", "-", "mean resultant force magnitude over mean contact force magnitude (YADE's unbalancedForce)",
         [](const Measure& m) { return m.unbalanced; });
  b.real("kinetic_J", "J", "kinetic energy of the fluctuating translations and the rotations",
         [](const Measure& m) { return m.kinetic; });
  b.real("dt_s", "s", "time step", [](const Measure& m) { return m.dt; });

  b.wet = true;
  b.real("u_c_Pa", "Pa", "capillary pressure u_a - u_w in force", [](const Measure& m) { return m.w.u_c; });
  b.real("n_bridges", "-", "liquid bridges (at contact and at a gap)",
         [](const Measure& m) { return static_cast<double>(m.w.n_bridges); });
  b.real("S_r", "-", "degree of saturation: sum of bridge volumes / void volume", [](const Measure& m) { return m.w.S_r; });
  b.real("water_content", "-", "gravimetric water content rho_w V_w / (rho_s V_s), rho_w = 1000 kg/m3",
         [](const Measure& m) { return m.w.water_content; });
  b.real("water_volume_m3", "m3", "sum of bridge volumes", [](const Measure& m) { return m.w.water_volume; });
  b.p_and_q("cap", "sigma_cap by Eq. 5 with the real branch vectors (the one in Sigma)",
            [](const Measure& m) -> const Mat3& { return m.w.sigma_cap; });
  b.p_and_q("cap_eq4", "sigma_cap by Eq. 4 from the tabulated tensors",
            [](const Measure& m) -> const Mat3& { return m.w.sigma_cap_eq4; });
  b.p_and_q("cap_eq5_bridge", "sigma_cap by Eq. 5 with branch lengths R1 + R2 + max(D, 0) (the bridges' own)",
            [](const Measure& m) -> const Mat3& { return m.w.sigma_cap_bridge; });
  b.real("rel_eq4_eq5", "-", "Frobenius norm of Eq. 4 - Eq. 5 (bridge lengths), relative to that of Eq. 5 (bridge lengths): the live check",
         [](const Measure& m) { return m.w.rel_eq4_eq5; });
  b.real("rel_eq4closed_eq5", "-", "the same with mu_Ssw and mu_Gamma in closed form from delta1, delta2, theta",
         [](const Measure& m) { return m.w.rel_eq4c_eq5; });
  b.real("eq4_eq5_flag", "-", "1 if rel_eq4_eq5 exceeds 1e-3 (the table's bound on V*; a warning is printed), else 0",
         [](const Measure& m) { return m.w.check_flag ? 1.0 : 0.0; });
  b.real("rel_overlap", "-", "Frobenius norm of Eq. 5 - Eq. 5 (bridge lengths), relative to that of Eq. 5: the effect of the overlaps",
         [](const Measure& m) { return m.w.rel_overlap; });
  b.p_and_q("Vw", "the Eq. 4 contribution -u_c mu_Vw / V", [](const Measure& m) -> const Mat3& { return m.w.c_Vw; });
  b.p_and_q("Ssw", "the Eq. 4 contribution -u_c mu_Ssw / V", [](const Measure& m) -> const Mat3& { return m.w.c_Ssw; });
  b.p_and_q("Saw", "the Eq. 4 contribution -gamma mu_Saw / V", [](const Measure& m) -> const Mat3& { return m.w.c_Saw; });
  b.p_and_q("Gamma", "the Eq. 4 contribution -gamma mu_Gamma / V",
            [](const Measure& m) -> const Mat3& { return m.w.c_Gamma; });
  b.p_and_q("total", "the total stress Sigma = sigma_cont + sigma_cap (Eq. 2)",
            [](const Measure& m) -> const Mat3& { return m.w.sigma_total; });
  b.p_and_q("bishop", "Bishop's capillary stress -u_c S_r delta (Eq. 10)",
            [](const Measure& m) -> const Mat3& { return m.w.bishop; });
  b.tensor("cap", "sigma_cap (Eq. 5, real branch vectors)", [](const Measure& m) -> const Mat3& { return m.w.sigma_cap; });
  b.tensor("cap_eq4", "sigma_cap (Eq. 4)", [](const Measure& m) -> const Mat3& { return m.w.sigma_cap_eq4; });
  b.tensor("total", "Sigma (Eq. 2)", [](const Measure& m) -> const Mat3& { return m.w.sigma_total; });
  b.tensor("Vw", "-u_c mu_Vw / V", [](const Measure& m) -> const Mat3& { return m.w.c_Vw; });
  b.tensor("Ssw", "-u_c mu_Ssw / V", [](const Measure& m) -> const Mat3& { return m.w.c_Ssw; });
  b.tensor("Saw", "-gamma mu_Saw / V", [](const Measure& m) -> const Mat3& { return m.w.c_Saw; });
  b.tensor("Gamma", "-gamma mu_Gamma / V", [](const Measure& m) -> const Mat3& { return m.w.c_Gamma; });
  return std::move(b.c);
}
}  // namespace

const std::vector<OutputColumn>& output_columns() {
  static const std::vector<OutputColumn> c = make_columns();
  return c;
}

std::vector<const OutputColumn*> scene_columns(bool wet) {
  std::vector<const OutputColumn*> v;
  for (const auto& c : output_columns())
    if (wet || !c.wet) v.push_back(&c);
  return v;
}

std::string csv_header(bool wet) {
  std::string h;
  for (const OutputColumn* c : scene_columns(wet)) h += (h.empty() ? "" : ",") + c->name;
  return h;
}

std::string csv_row(const Measure& m) {
  std::string row;
  bool first = true;
  for (const OutputColumn* c : scene_columns(m.wet)) {
    if (!first) row += ',';
    first = false;
    switch (c->format) {
      case F::integer: row += fmt::format("{}", static_cast<std::int64_t>(c->value(m))); break;
      case F::real: row += fmt::format("{:.10g}", c->value(m)); break;
      case F::real12: row += fmt::format("{:.12g}", c->value(m)); break;
      case F::text: row += m.stage_type; break;
    }
  }
  return row;
}

std::vector<std::string> hdf5_columns(bool wet) {
  std::vector<std::string> v;
  for (const OutputColumn* c : scene_columns(wet))
    if (c->in_hdf5()) v.push_back(c->name);
  return v;
}

std::vector<double> hdf5_row(const Measure& m) {
  std::vector<double> v;
  for (const OutputColumn* c : scene_columns(m.wet))
    if (c->in_hdf5()) v.push_back(c->value(m));
  return v;
}

std::string column_table_markdown() {
  std::string t = "| column | unit | scenes | meaning |\n| --- | --- | --- | --- |\n";
  const auto& c = output_columns();
  for (std::size_t k = 0; k < c.size();) {
    std::size_t e = k + 1;
    if (!c[k].family.empty())
      while (e < c.size() && c[e].family == c[k].family && c[e].wet == c[k].wet) ++e;
    const std::string name = e - k > 1 ? fmt::format("`{}` ... `{}`", c[k].name, c[e - 1].name) : "`" + c[k].name + "`";
    std::string meaning = c[k].meaning;
    if (e - k > 1) meaning.replace(meaning.find(", component AB (row-major)"), std::string::npos, ", components 11 ... 33 (row-major)");
    t += fmt::format("| {} | {} | {} | {} |\n", name, c[k].unit, c[k].wet ? "wet" : "all", meaning);
    k = e;
  }
  return t;
}

}  // namespace munsat::runtime
