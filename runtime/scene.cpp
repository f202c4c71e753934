#include "runtime/scene.hpp"

#include <cmath>
#include <cstdlib>
#include <optional>
#include <fstream>
#include <set>
#include <sstream>
#include <fmt/format.h>
#include <toml++/toml.h>

#include "common/input_error.hpp"
#include "runtime/contact/laws.hpp"
#include "runtime/packing.hpp"

namespace munsat::runtime {

const std::string& default_scene_text() {
  static const std::string t = R"(# munsat-run default scene: one dense packing, dry then wet, sheared at constant volume (R = 1).
# 1000 nearly monodisperse spheres (radius 12.5 um +- 5 %), glass-like density, E = 100 MPa
# (overlaps ~ 2e-4 R at 20 kPa), generated as a gas and compacted dry without friction to p = 20 kPa
# (a dense packing); then wetted: water on glass (gamma = 0.073 N/m, theta = 0) at the suction
# u_c = 20 kPa, a bridge at every contact, re-equilibrated at the same total mean stress
# p = 20 kPa (Eq. 2); then sheared along the strain path of Eq. 6 with R = 1 to ||eps|| = 2 %.
# The capillary table is made for the scene and cached (material.table omitted = "auto").
[material]
density = 2650.0
young = 1.0e8
stiffness_ratio = 0.25
friction_deg = 30.0
surface_tension = 0.073
contact_angle = 0.0

[particles]
count = 1000
radius_min = 11.875e-6
radius_max = 13.125e-6

[output]
every = 2000

[[stage]]
type = "generate"
porosity = 0.75
seed = 1

[[stage]]
type = "compact"
p = 20.0e3
friction_deg = 0.0

[[stage]]
type = "wet"
u_c = 20.0e3
p = 20.0e3

[[stage]]
type = "strain_path"
R = 1.0
rate = 20.0
target = 0.02
)";
  return t;
}

namespace {

std::string node_str(const toml::node& n) {
  std::ostringstream os;
  if (auto s = n.as_string()) os << '"' << s->get() << '"';
  else if (auto a = n.as_array()) { os << *a; }
  else if (auto t = n.as_table()) { (void)t; os << "{table}"; }
  else if (auto d = n.as_floating_point()) os << d->get();
  else if (auto i = n.as_integer()) os << i->get();
  else if (auto b = n.as_boolean()) os << (b->get() ? "true" : "false");
  else os << "?";
  std::string s = os.str();
  if (s.size() > 120) s = s.substr(0, 117) + "...";
  return s;
}

std::string fmtd(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

// Reads the keys of one table, remembering which were consumed.
class Reader {
 public:
  Reader(const toml::table* t, std::string prefix) : t_(t), prefix_(std::move(prefix)) {}
  std::string key(const std::string& k) const { return prefix_.empty() ? k : prefix_ + "." + k; }
  const toml::node* get(const std::string& k) {
    used_.insert(k);
    return t_ ? t_->get(k) : nullptr;
  }
  // A real number in [lo, hi] (inclusive flags) or the default.
  double num(const std::string& k, double def, double lo, double hi, bool lo_incl, bool hi_incl,
             const std::string& allowed) {
    const toml::node* n = get(k);
    if (!n) return def;
    double x;
    if (auto d = n->as_floating_point()) x = d->get();
    else if (auto i = n->as_integer()) x = static_cast<double>(i->get());
    else throw InputError(key(k), node_str(*n), "expected a number; allowed: " + allowed);
    const bool ok = std::isfinite(x) && (lo_incl ? x >= lo : x > lo) && (hi_incl ? x <= hi : x < hi);
    if (!ok) throw InputError(key(k), fmtd(x), "allowed: " + allowed);
    return x;
  }
  std::int64_t integer(const std::string& k, std::int64_t def, std::int64_t lo, std::int64_t hi,
                       const std::string& allowed) {
    const toml::node* n = get(k);
    if (!n) return def;
    auto i = n->as_integer();
    if (!i) throw InputError(key(k), node_str(*n), "expected an integer; allowed: " + allowed);
    if (i->get() < lo || i->get() > hi) throw InputError(key(k), std::to_string(i->get()), "allowed: " + allowed);
    return i->get();
  }
  bool boolean(const std::string& k, bool def) {
    const toml::node* n = get(k);
    if (!n) return def;
    auto b = n->as_boolean();
    if (!b) throw InputError(key(k), node_str(*n), "expected true or false");
    return b->get();
  }
  std::string str(const std::string& k, const std::string& def) {
    const toml::node* n = get(k);
    if (!n) return def;
    auto s = n->as_string();
    if (!s) throw InputError(key(k), node_str(*n), "expected a string");
    return s->get();
  }
  void finish(const std::string& allowed) const {
    if (!t_) return;
    for (auto&& [k, v] : *t_) {
      const std::string ks(k.str());
      if (!used_.count(ks)) throw InputError(key(ks), node_str(v), "unknown key; allowed keys: " + allowed);
    }
  }

 private:
  const toml::table* t_;
  std::string prefix_;
  std::set<std::string> used_;
};

const toml::table* subtable(const toml::table& root, const std::string& name) {
  const toml::node* n = root.get(name);
  if (!n) return nullptr;
  if (!n->is_table()) throw InputError(name, node_str(*n), "expected a table [" + name + "]");
  return n->as_table();
}

void apply_override(toml::table& root, const std::string& ov) {
  const auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set", ov, "expected KEY=VALUE, e.g. stage.2.rate=5.0");
  const std::string path = ov.substr(0, eq), value = ov.substr(eq + 1);
  std::vector<std::string> seg;
  {
    std::stringstream ss(path);
    std::string s;
    while (std::getline(ss, s, '.')) seg.push_back(s);
  }
  if (seg.empty() || seg.back().empty()) throw InputError("--set", ov, "expected KEY=VALUE");
  // parse the value as TOML, or take it as a bare string
  toml::table vt;
  bool parsed = true;
  try {
    vt = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = false;
  }
  toml::table* cur = &root;
  for (std::size_t k = 0; k + 1 < seg.size(); ++k) {
    const std::string& s = seg[k];
    toml::node* n = cur->get(s);
    if (n && n->is_array()) {
      const std::string& idx = seg[k + 1];
      char* end = nullptr;
      const long ix = std::strtol(idx.c_str(), &end, 10);
      toml::array& arr = *n->as_array();
      if (idx.empty() || *end != '\0' || ix < 0 || static_cast<std::size_t>(ix) >= arr.size())
        throw InputError("--set " + path, value,
                         "index '" + idx + "' out of range: the scene's " + s + " array has " +
                             std::to_string(arr.size()) + " entries (0-based)");
      toml::node* e = arr.get(static_cast<std::size_t>(ix));
      if (!e->is_table()) throw InputError("--set " + path, value, "not a table entry");
      cur = e->as_table();
      ++k;
      if (k + 1 >= seg.size()) throw InputError("--set " + path, value, "a key is needed after the index");
      continue;
    }
    if (!n) {
      cur->insert_or_assign(s, toml::table{});
      n = cur->get(s);
    }
    if (!n->is_table()) throw InputError("--set " + path, value, "'" + s + "' is not a table");
    cur = n->as_table();
  }
  if (parsed) cur->insert_or_assign(seg.back(), *vt.get("v"));
  else cur->insert_or_assign(seg.back(), value);
}

// Splits a line into numbers; false when a token is not a number (strtod must consume all of it).
bool parse_numbers(const std::string& line, std::vector<double>& out, std::string& bad_token) {
  out.clear();
  std::istringstream ls(line);
  std::string tok;
  while (ls >> tok) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') {
      bad_token = tok;
      return false;
    }
    out.push_back(v);
  }
  return true;
}

// A packing file of munsat-run --export-packing: line 1 a comment, line 2 the cell matrix H (9
// numbers, row-major, m), then one sphere "x y z r" (m) per line; blank lines and lines starting
// with '#' are skipped. Every line is checked: a bad one is named by file:line and what was expected.
void read_packing_file(Scene& sc) {
  const std::string& path = sc.file;
  std::ifstream in(path);
  if (!in) throw InputError("particles.file", path, "a readable packing file (munsat-run --export-packing)");
  std::string line;
  std::vector<double> v;
  std::string bad;
  long number = 0;
  bool have_cell = false;
  auto where = [&] { return path + ":" + std::to_string(number); };
  auto shown = [&] { return line.size() > 80 ? line.substr(0, 77) + "..." : line; };
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (!have_cell) {
      if (!parse_numbers(line, v, bad) || v.size() != 9)
        throw InputError("particles.file", where(),
                         "expected the cell matrix H: 9 numbers (row-major, m), got \"" + shown() + "\"");
      for (int c = 0; c < 9; ++c) {
        if (!std::isfinite(v[c]))
          throw InputError("particles.file", where(), "cell matrix entry " + std::to_string(c) + " is " + fmtd(v[c]) +
                                                          ": every entry must be finite");
        sc.cell_matrix[c] = v[c];
      }
      for (int c = 0; c < 3; ++c)
        if (!(v[4 * c] > 0.0))
          throw InputError("particles.file", where(),
                           "cell matrix diagonal entry H" + std::to_string(c) + std::to_string(c) + " = " +
                               fmtd(v[4 * c]) + ": the diagonal (cell edge lengths, m) must be > 0");
      have_cell = true;
      continue;
    }
    if (!parse_numbers(line, v, bad) || v.size() != 4)
      throw InputError("particles.file", where(), "expected a sphere 'x y z r' (4 numbers, m), got \"" + shown() + "\"");
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(v[c]))
        throw InputError("particles.file", where(), "non-finite value " + fmtd(v[c]) + " in \"" + shown() + "\"");
    if (!(v[3] > 0.0)) throw InputError("particles.file", where(), "radius " + fmtd(v[3]) + " must be > 0 (m)");
    sc.positions.push_back({v[0], v[1], v[2], v[3]});
  }
  if (in.bad()) throw InputError("particles.file", path, "read error");
  if (!have_cell) throw InputError("particles.file", path, "no cell matrix line (9 numbers) found");
  if (sc.positions.empty()) throw InputError("particles.file", path, "at least one 'x y z r' line");
  for (int c = 0; c < 3; ++c) sc.cell_size[c] = sc.cell_matrix[4 * c];
}

// Reads material.<key>, the name of a law of Set, and the [material] keys that law declares
// (ParamSpec: default, range, wording), into values; their names are added to allowed.
template <class Set>
std::string read_law(Reader& r, const char* key, const std::string& def, MaterialValues& values, std::string& allowed) {
  const std::string name = r.str(key, def);
  const int index = Set::index_of(name);
  if (index < 0) throw InputError(r.key(key), "\"" + name + "\"", "one of " + Set::names_text());
  for (const ParamSpec& ps : Set::params_of(index)) {
    if (values.has(ps.key)) continue;  // a key two laws read (poisson)
    values.set(ps.key, r.num(ps.key, ps.default_value, ps.lo, ps.hi, ps.lo_inclusive, ps.hi_inclusive, ps.allowed));
    allowed += std::string(", ") + ps.key;
  }
  return name;
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& source,
                  const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << e.description() << " at line " << e.source().begin.line << ", column " << e.source().begin.column;
    throw InputError("scene", source, "not valid TOML: " + os.str());
  }
  for (const auto& ov : overrides) apply_override(root, ov);

  Scene sc;
  {
    std::ostringstream os;
    os << root;
    sc.text = os.str();
  }
  for (auto&& [k, v] : root) {
    static const std::set<std::string> top{"material", "particles", "cell", "integrator", "output", "stage"};
    if (!top.count(std::string(k.str())))
      throw InputError(std::string(k.str()), node_str(v),
                       "unknown key; allowed top-level keys: material, particles, cell, integrator, output, stage");
  }
  {
    Reader r(subtable(root, "material"), "material");
    sc.density = r.num("density", sc.density, 0, 1e300, false, true, "> 0 (kg/m3)");
    sc.young = r.num("young", sc.young, 0, 1e300, false, true, "> 0 (Pa)");
    sc.friction_deg = r.num("friction_deg", sc.friction_deg, 0, 90, true, false, "[0, 90) degrees");
    sc.surface_tension = r.num("surface_tension", sc.surface_tension, 0, 1e300, false, true, "> 0 (N/m)");
    sc.contact_angle = r.num("contact_angle", sc.contact_angle, 0, 90, true, false, "[0, 90) degrees");
    sc.table = r.str("table", sc.table);
    sc.table_tolerance = r.num("table_tolerance", sc.table_tolerance, 1e-9, 0.1, true, true,
                               "[1e-9, 0.1] (certified F* error of a table made for the scene)");
    std::string allowed =
        "density, young, friction_deg, surface_tension, contact_angle, table, table_tolerance, normal, tangential, rolling";
    ContactChoice& c = sc.contact;
    c.normal = read_law<LawSet<NormalLaws>>(r, "normal", c.normal, c.values, allowed);
    c.tangential = read_law<LawSet<TangentialLaws>>(r, "tangential", c.tangential, c.values, allowed);
    c.rolling = read_law<LawSet<RollingLaws>>(r, "rolling", c.rolling, c.values, allowed);
    c.values.set("young", sc.young);
    if (c.values.has(LinearTangential::kStiffnessRatio.key))
      sc.stiffness_ratio = c.values.get(LinearTangential::kStiffnessRatio.key);
    r.finish(allowed);
  }
  {
    Reader r(subtable(root, "particles"), "particles");
    sc.count = r.integer("count", sc.count, 1, 100'000'000, "an integer from 1 to 100000000 (10^8)");
    sc.radius_min = r.num("radius_min", sc.radius_min, 0, 1e300, false, true, "> 0 (m)");
    sc.radius_max = r.num("radius_max", std::max(sc.radius_max, sc.radius_min), sc.radius_min, 1e300, true, true,
                          ">= particles.radius_min = " + fmtd(sc.radius_min) + " (m)");
    sc.allow_overlap = r.boolean("allow_overlap", sc.allow_overlap);
    if (const toml::node* n = r.get("positions")) {
      const toml::array* a = n->as_array();
      if (!a) throw InputError("particles.positions", node_str(*n), "expected an array of [x, y, z, r] arrays (m)");
      for (std::size_t k = 0; k < a->size(); ++k) {
        const std::string key = "particles.positions[" + std::to_string(k) + "]";
        const toml::array* e = a->get(k)->as_array();
        if (!e || e->size() != 4) throw InputError(key, node_str(*a->get(k)), "expected [x, y, z, r] (m)");
        std::array<double, 4> v{};
        for (std::size_t c = 0; c < 4; ++c) {
          const toml::node* x = e->get(c);
          if (auto d = x->as_floating_point()) v[c] = d->get();
          else if (auto i = x->as_integer()) v[c] = static_cast<double>(i->get());
          else throw InputError(key, node_str(*e), "expected numbers [x, y, z, r] (m)");
          if (!std::isfinite(v[c]))
            throw InputError(key, node_str(*e), "expected finite numbers [x, y, z, r] (m)");
        }
        if (!(v[3] > 0.0) || !std::isfinite(v[3]))
          throw InputError(key + ".r", fmtd(v[3]), "radius must be > 0 (m)");
        sc.positions.push_back(v);
      }
    }
    sc.file = r.str("file", "");
    if (!sc.file.empty()) {
      if (!sc.positions.empty()) throw InputError("particles.file", sc.file, "give either particles.file or particles.positions");
      read_packing_file(sc);
    }
    r.finish("count, radius_min, radius_max, positions, file, allow_overlap");
  }
  {
    Reader r(subtable(root, "cell"), "cell");
    if (const toml::node* n = r.get("size")) {
      const toml::array* a = n->as_array();
      if (!a || a->size() != 3) throw InputError("cell.size", node_str(*n), "expected [Lx, Ly, Lz] > 0 (m)");
      for (std::size_t c = 0; c < 3; ++c) {
        const toml::node* x = a->get(c);
        double v = 0.0;
        if (auto d = x->as_floating_point()) v = d->get();
        else if (auto i = x->as_integer()) v = static_cast<double>(i->get());
        else throw InputError("cell.size", node_str(*n), "expected [Lx, Ly, Lz] > 0 (m)");
        if (!(v > 0.0) || !std::isfinite(v)) throw InputError("cell.size", node_str(*n), "expected [Lx, Ly, Lz] > 0 and finite (m)");
        sc.cell_size[c] = v;
      }
    }
    r.finish("size");
  }
  {
    Reader r(subtable(root, "integrator"), "integrator");
    sc.damping = r.num("damping", sc.damping, 0, 1, true, false, "[0, 1)");
    sc.dt_fraction = r.num("dt_fraction", sc.dt_fraction, 0, 1, false, true, "(0, 1]");
    sc.dt = r.num("dt", sc.dt, 0, 1e300, true, true, ">= 0 (s); 0 = automatic");
    sc.skin_factor = r.num("skin_factor", sc.skin_factor, 0, 10, false, true, "(0, 10] (times the mean radius)");
    sc.interaction_gap = r.num("interaction_gap", sc.interaction_gap, 0, 1e300, true, true, ">= 0 (m)");
    sc.threads = r.integer("threads", sc.threads, 0, 4096, "0 (OpenMP default) or an integer from 1 to 4096");
    r.finish("damping, dt_fraction, dt, skin_factor, interaction_gap, threads");
  }
  {
    Reader r(subtable(root, "output"), "output");
    sc.out_dir = r.str("dir", sc.out_dir);
    sc.csv = r.str("csv", sc.csv);
    sc.hdf5 = r.str("hdf5", sc.hdf5);
    sc.every = r.integer("every", sc.every, 1, INT64_MAX, "an integer >= 1 (steps)");
    sc.vtk_every = r.integer("vtk_every", sc.vtk_every, 0, INT64_MAX, "0 (off) or >= 1 (steps)");
    sc.orientations = r.boolean("orientations", sc.orientations);
    sc.checkpoint = r.str("checkpoint", sc.checkpoint);
    sc.checkpoint_every = r.integer("checkpoint_every", sc.checkpoint_every, 0, INT64_MAX, "0 (at the end only) or >= 1");
    sc.progress_interval = r.num("progress_interval", sc.progress_interval, 0, 1e300, true, true, ">= 0 (s); 0 = off");
    if (r.get("near_range")) sc.near_range = r.num("near_range", 0.0, 0, 1, true, true, "[0, 1] (gap over R_i + R_j)");
    r.finish("dir, csv, hdf5, every, vtk_every, orientations, checkpoint, checkpoint_every, progress_interval, near_range");
  }
  if (const toml::node* n = root.get("stage")) {
    const toml::array* a = n->as_array();
    if (!a) throw InputError("stage", node_str(*n), "expected an array of tables [[stage]]");
    for (std::size_t k = 0; k < a->size(); ++k) {
      const std::string pre = "stage." + std::to_string(k);
      const toml::table* t = a->get(k)->as_table();
      if (!t) throw InputError(pre, node_str(*a->get(k)), "expected a table [[stage]]");
      Reader r(t, pre);
      StageSpec st;
      st.key = pre;
      st.file_index = static_cast<int>(k);
      const bool skip = r.boolean("skip", false);
      const std::string type = r.str("type", "");
      if (type.empty()) throw InputError(pre + ".type", "(missing)", "one of " + stage_type_list());
      const std::optional<StageType> parsed = parse_stage_type(type);
      if (!parsed) throw InputError(pre + ".type", "\"" + type + "\"", "one of " + stage_type_list());
      st.type = *parsed;
      // a generate stage takes no DEM steps (its own limits: runtime/packing.hpp), so max_steps and
      // damping are not its keys
      std::string allowed = "type, skip";
      if (st.type != StageType::generate) {
        st.max_steps = st.type == StageType::wet
                           ? r.integer("max_steps", st.max_steps, 0, INT64_MAX, "an integer >= 0 (0: impose u_c only)")
                           : r.integer("max_steps", st.max_steps, 1, INT64_MAX, "an integer >= 1");
        if (r.get("damping")) st.damping = r.num("damping", 0.0, 0, 1, true, false, "[0, 1) (Cundall damping of this stage)");
        allowed += ", max_steps, damping";
      }
      auto servo = [&]() {
        st.p_given = r.get("p") != nullptr;
        st.p = r.num("p", st.p, 0, 1e300, false, true, "> 0 (Pa)");
        st.unbalanced_tol = r.num("unbalanced_tol", st.unbalanced_tol, 0, 1e300, false, true, "> 0");
        st.stress_tol = r.num("stress_tol", st.stress_tol, 0, 1e300, false, true, "> 0 (relative)");
        st.max_rate = r.num("max_rate", st.max_rate, 0, 1e300, false, true, "> 0 (1/s)");
        st.gain = r.num("gain", st.gain, 0, 1, false, true, "(0, 1]");
        allowed += ", p, unbalanced_tol, stress_tol, max_rate, gain";
      };
      switch (st.type) {
        case StageType::generate:
          st.method = r.str("method", st.method);
          if (st.method != "insert" && st.method != "quench")
            throw InputError(pre + ".method", "\"" + st.method + "\"", "\"insert\" or \"quench\"");
          if (st.method == "insert")
            st.porosity = r.num("porosity", st.porosity, 0.4, 1.0, true, false, "[0.4, 1) (method insert)");
          else
            st.porosity = r.num("porosity", st.porosity, kQuenchMinPorosity, 1.0, true, false,
                                fmt::format("[{}, 1) (method quench)", kQuenchMinPorosity));
          st.seed = r.integer("seed", st.seed, 0, INT64_MAX, "an integer >= 0");
          allowed += ", method, porosity, seed";
          break;
        case StageType::compact:
          servo();
          st.friction_deg = r.num("friction_deg", sc.friction_deg, 0, 90, true, false, "[0, 90) degrees");
          allowed += ", friction_deg";
          break;
        case StageType::stabilize:
          servo();
          break;
        case StageType::wet:
          servo();
          if (!r.get("u_c")) throw InputError(pre + ".u_c", "(missing)", "required for a wet stage: > 0 (Pa)");
          st.u_c = r.num("u_c", 0.0, 0, 1e300, false, true, "> 0 (Pa, capillary pressure u_a - u_w)");
          st.form_distant = r.boolean("form_distant", false);
          allowed += ", u_c, form_distant";
          break;
        case StageType::strain_path:
          st.R = r.num("R", st.R, 0, 1e300, true, true, "R >= 0 (Eq. 6; R = 0 is the oedometric path)");
          st.rate = r.num("rate", st.rate, 0, 1e300, false, true, "> 0 (1/s)");
          st.target = r.num("target", st.target, 0, 1e300, false, true, "> 0 (||eps|| of Eq. 7)");
          allowed += ", R, rate, target";
          break;
        case StageType::triaxial:
          servo();
          st.rate = r.num("rate", st.rate, 0, 1e300, false, true, "> 0 (1/s)");
          st.target_eps1 = r.num("target_eps1", st.target_eps1, 0, 1e300, false, true, "> 0");
          if (r.get("lateral_stress"))
            st.lateral_stress = r.num("lateral_stress", 0, 0, 1e300, false, true, "> 0 (Pa)");
          allowed += ", rate, target_eps1, lateral_stress";
          break;
      }
      r.finish(allowed);
      if (!skip) sc.stages.push_back(st);
    }
  }
  if (sc.stages.empty()) throw InputError("stage", "(none)", "at least one [[stage]] that is not skipped");
  for (std::size_t k = 1; k < sc.stages.size(); ++k)
    if (sc.stages[k].type == StageType::generate)
      throw InputError(sc.stages[k].key + ".type", "\"generate\"", "generate must be the first (not skipped) stage");
  const bool gen = sc.stages[0].type == StageType::generate;
  if (!gen && sc.positions.empty())
    throw InputError(sc.stages[0].key + ".type", "\"" + std::string(stage_name(sc.stages[0].type)) + "\"",
                     "the first stage must be generate unless particles.positions lists the particles");
  if (!sc.positions.empty()) {
    if (gen) throw InputError(sc.stages[0].key + ".type", "\"generate\"", "not allowed with particles.positions");
    if (sc.cell_size[0] <= 0.0) throw InputError("cell.size", "(missing)", "required with particles.positions: [Lx, Ly, Lz] > 0 (m)");
    if (!sc.allow_overlap) {
      // brute-force overlap check with minimum image (orthogonal initial cell)
      const auto& P = sc.positions;
      for (std::size_t i = 0; i < P.size(); ++i)
        for (std::size_t j = i + 1; j < P.size(); ++j) {
          double d2 = 0.0;
          for (int c = 0; c < 3; ++c) {
            double d = P[j][c] - P[i][c];
            d -= sc.cell_size[c] * std::round(d / sc.cell_size[c]);
            d2 += d * d;
          }
          const double rs = P[i][3] + P[j][3];
          if (d2 < rs * rs)
            throw InputError("particles.positions[" + std::to_string(j) + "]",
                             "overlap " + fmtd(rs - std::sqrt(d2)) + " m with particles.positions[" + std::to_string(i) + "]",
                             "initial particles must not overlap (set particles.allow_overlap = true to allow)");
        }
    }
  }
  return sc;
}

Scene load_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("scene", path, "a readable TOML file");
  std::ostringstream os;
  os << in.rdbuf();
  return parse_scene(os.str(), path, overrides);
}

}  // namespace munsat::runtime
