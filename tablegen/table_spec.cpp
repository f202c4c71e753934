#include "tablegen/table_spec.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "common/input_error.hpp"
#include "common/table_certificate.hpp"

namespace munsat::tablegen {

namespace {

std::string show(const toml::node& n) {
  std::ostringstream os;
  if (n.is_string())
    os << '"' << *n.value<std::string>() << '"';
  else if (n.is_table())
    os << "{ " << *n.as_table() << " }";
  else if (n.is_array())
    os << *n.as_array();
  else if (n.is_floating_point())
    os << fmt::format("{}", *n.value<double>());
  else if (n.is_integer())
    os << *n.value<long long>();
  else if (n.is_boolean())
    os << (*n.value<bool>() ? "true" : "false");
  else
    os << "(a " << n.type() << ")";
  return os.str();
}

void check_keys(const toml::table& t, const std::string& prefix, const std::set<std::string>& allowed) {
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (!allowed.count(key)) {
      std::string list;
      for (auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(prefix + key, show(v), "unknown key (misspelled?); allowed here: " + list);
    }
  }
}

const toml::table& require_table(const toml::table& t, const std::string& prefix, const std::string& key) {
  const toml::node* n = t.get(key);
  if (!n) throw InputError(prefix + key, "(missing)", "a table [" + prefix + key + "] is required");
  if (!n->is_table()) throw InputError(prefix + key, show(*n), "must be a table");
  return *n->as_table();
}

const toml::node& require(const toml::table& t, const std::string& prefix, const std::string& key,
                          const std::string& what) {
  const toml::node* n = t.get(key);
  if (!n) throw InputError(prefix + key, "(missing)", "required: " + what);
  return *n;
}

double number(const toml::node& n, const std::string& key, const std::string& what) {
  if (!n.is_number()) throw InputError(key, show(n), "must be a number: " + what);
  const double v = *n.value<double>();
  if (!std::isfinite(v)) throw InputError(key, show(n), "must be finite: " + what);
  return v;
}

long long integer(const toml::node& n, const std::string& key, const std::string& what) {
  if (!n.is_integer()) throw InputError(key, show(n), "must be an integer: " + what);
  return *n.value<long long>();
}

// A list of numbers or a range table; each value checked by `ok` (described by `allowed`).
std::vector<double> axis(const toml::node& n, const std::string& key, const std::string& default_spacing,
                         const std::function<bool(double)>& ok, const std::string& allowed) {
  std::vector<double> v;
  if (n.is_array()) {
    const auto& a = *n.as_array();
    if (a.empty()) throw InputError(key, "[]", "a non-empty list of numbers " + allowed);
    for (std::size_t i = 0; i < a.size(); ++i) v.push_back(number(a[i], fmt::format("{}[{}]", key, i), allowed));
  } else if (n.is_table()) {
    const auto& t = *n.as_table();
    check_keys(t, key + ".", {"min", "max", "count", "spacing"});
    const double lo = number(require(t, key + ".", "min", "a number " + allowed), key + ".min", allowed);
    const double hi = number(require(t, key + ".", "max", "a number " + allowed), key + ".max", allowed);
    const long long count = integer(require(t, key + ".", "count", "an integer >= 1"), key + ".count", ">= 1");
    std::string spacing = default_spacing;
    if (const toml::node* sp = t.get("spacing")) {
      if (!sp->is_string()) throw InputError(key + ".spacing", show(*sp), "\"linear\" or \"geometric\"");
      spacing = *sp->value<std::string>();
      if (spacing != "linear" && spacing != "geometric")
        throw InputError(key + ".spacing", show(*sp), "\"linear\" or \"geometric\"");
    }
    if (count < 1 || count > 100000) throw InputError(key + ".count", std::to_string(count), "an integer in [1, 100000]");
    if (!ok(lo)) throw InputError(key + ".min", fmt::format("{}", lo), "must be " + allowed);
    if (!ok(hi)) throw InputError(key + ".max", fmt::format("{}", hi), "must be " + allowed);
    if (count == 1 && lo != hi) throw InputError(key + ".count", "1", "must be >= 2 when min != max");
    if (count > 1 && !(hi > lo))
      throw InputError(key + ".max", fmt::format("{}", hi), fmt::format("must be > min = {} (axes increase)", lo));
    if (spacing == "geometric" && lo <= 0)
      throw InputError(key + ".min", fmt::format("{}", lo), "must be > 0 for geometric spacing");
    for (long long i = 0; i < count; ++i) {
      const double f = count == 1 ? 0.0 : double(i) / double(count - 1);
      v.push_back(spacing == "linear" ? lo + (hi - lo) * f : lo * std::pow(hi / lo, f));
    }
    v.front() = lo;
    v.back() = hi;  // exact ends
  } else {
    throw InputError(key, show(n), "a list of numbers or a range { min, max, count [, spacing] }");
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!ok(v[i])) throw InputError(fmt::format("{}[{}]", key, i), fmt::format("{}", v[i]), "must be " + allowed);
    if (i > 0 && !(v[i] > v[i - 1]))
      throw InputError(fmt::format("{}[{}]", key, i), fmt::format("{}", v[i]),
                       fmt::format("axis must be strictly increasing (previous value {})", v[i - 1]));
  }
  return v;
}

// [min, max] pair of positive numbers.
std::pair<double, double> positive_pair(const toml::node& n, const std::string& key) {
  const auto* a = n.as_array();
  if (!a || a->size() != 2) throw InputError(key, show(n), "a list [min, max] of two numbers > 0");
  const double lo = number((*a)[0], key + "[0]", "> 0"), hi = number((*a)[1], key + "[1]", "> 0");
  if (!(lo > 0)) throw InputError(key + "[0]", fmt::format("{}", lo), "must be > 0");
  if (!(hi >= lo)) throw InputError(key + "[1]", fmt::format("{}", hi), fmt::format("must be >= min = {}", lo));
  return {lo, hi};
}

}  // namespace

TableSpec parse_table_spec(std::string_view text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError("spec", fmt::format("{} (line {}, column {})", source, b.line, b.column),
                     fmt::format("not valid TOML: {}", e.description()));
  }
  TableSpec s;
  s.text = std::string(text);
  s.source = source;
  check_keys(root, "", {"material", "grid", "solver", "adapt"});

  const toml::table& mat = require_table(root, "", "material");
  check_keys(mat, "material.", {"name", "surface_tension", "theta_deg"});
  const toml::node& name = require(mat, "material.", "name", "a string naming the material");
  if (!name.is_string() || name.value<std::string>()->empty())
    throw InputError("material.name", show(name), "a non-empty string");
  s.material = *name.value<std::string>();
  s.surface_tension = number(require(mat, "material.", "surface_tension", "gamma in N/m, > 0"),
                             "material.surface_tension", "gamma in N/m, > 0");
  if (!(s.surface_tension > 0))
    throw InputError("material.surface_tension", fmt::format("{}", s.surface_tension), "gamma in N/m, must be > 0");
  s.theta_deg = axis(require(mat, "material.", "theta_deg", "contact angles in degrees, in [0, 90)"),
                     "material.theta_deg", "linear", [](double v) { return v >= 0 && v < 90; },
                     "in [0, 90) degrees");

  const toml::table& grid = require_table(root, "", "grid");
  check_keys(grid, "grid.", {"ustar", "ustar_from", "r", "n_gap"});
  const bool has_u = grid.get("ustar") != nullptr, has_from = grid.get("ustar_from") != nullptr;
  if (has_u && has_from)
    throw InputError("grid.ustar_from", show(*grid.get("ustar_from")), "give either grid.ustar or grid.ustar_from, not both");
  if (!has_u && !has_from)
    throw InputError("grid.ustar", "(missing)", "required: u* values (list or range), or grid.ustar_from");
  if (has_u) {
    s.ustar = axis(*grid.get("ustar"), "grid.ustar", "geometric", [](double v) { return v > 0; }, "> 0");
  } else {
    const toml::node& fn = *grid.get("ustar_from");
    if (!fn.is_table()) throw InputError("grid.ustar_from", show(fn), "a table { capillary_pressure_pa, particle_radius_m, count }");
    const auto& f = *fn.as_table();
    check_keys(f, "grid.ustar_from.", {"capillary_pressure_pa", "particle_radius_m", "count"});
    const auto pc = positive_pair(require(f, "grid.ustar_from.", "capillary_pressure_pa", "[min, max] in Pa"),
                                  "grid.ustar_from.capillary_pressure_pa");
    const auto rad = positive_pair(require(f, "grid.ustar_from.", "particle_radius_m", "[min, max] in m"),
                                   "grid.ustar_from.particle_radius_m");
    const long long count = integer(require(f, "grid.ustar_from.", "count", "an integer >= 2"),
                                    "grid.ustar_from.count", ">= 2");
    if (count < 2 || count > 100000) throw InputError("grid.ustar_from.count", std::to_string(count), "an integer in [2, 100000]");
    const double lo = pc.first * rad.first / s.surface_tension, hi = pc.second * rad.second / s.surface_tension;
    if (!(hi > lo))
      throw InputError("grid.ustar_from", fmt::format("u* range [{}, {}]", lo, hi), "must give max u* > min u*");
    for (long long i = 0; i < count; ++i) s.ustar.push_back(lo * std::pow(hi / lo, double(i) / double(count - 1)));
    s.ustar.front() = lo;
    s.ustar.back() = hi;
  }
  s.r = axis(require(grid, "grid.", "r", "radius ratios R2/R1 >= 1 (list or range)"), "grid.r", "geometric",
             [](double v) { return v >= 1; }, ">= 1");
  const long long ng = integer(require(grid, "grid.", "n_gap", "an integer in [5, 2000]"), "grid.n_gap", "in [5, 2000]");
  if (ng < 5 || ng > 2000) throw InputError("grid.n_gap", std::to_string(ng), "an integer in [5, 2000]");
  s.n_gap = int(ng);

  if (const toml::node* sn = root.get("solver")) {
    if (!sn->is_table()) throw InputError("solver", show(*sn), "must be a table");
    const auto& sol = *sn->as_table();
    check_keys(sol, "solver.", {"rel_tol"});
    if (const toml::node* t = sol.get("rel_tol")) {
      s.rel_tol = number(*t, "solver.rel_tol", "in [1e-14, 1e-4]");
      if (!(s.rel_tol >= 1e-14 && s.rel_tol <= 1e-4))
        throw InputError("solver.rel_tol", fmt::format("{}", s.rel_tol), "in [1e-14, 1e-4]");
    }
  }
  if (const toml::node* an = root.get("adapt")) {
    if (!an->is_table()) throw InputError("adapt", show(*an), "must be a table");
    const auto& ad = *an->as_table();
    check_keys(ad, "adapt.", {"tolerance", "quantities", "max_curves"});
    s.tolerance = number(require(ad, "adapt.", "tolerance", "the certified error to reach, in [1e-9, 0.1]"),
                         "adapt.tolerance", "in [1e-9, 0.1]");
    check_tolerance(s.tolerance, "adapt.tolerance");
    if (const toml::node* qn = ad.get("quantities")) {
      const auto* qa = qn->as_array();
      std::string allowed;
      for (auto qname : certificate::kQuantityNames) allowed += (allowed.empty() ? "" : ", ") + std::string(qname);
      if (!qa || qa->empty()) throw InputError("adapt.quantities", show(*qn), "a non-empty list of names from: " + allowed);
      for (std::size_t i = 0; i < qa->size(); ++i) {
        const toml::node& e = (*qa)[i];
        if (!e.is_string() || certificate::quantity_index(*e.value<std::string>()) < 0)
          throw InputError(fmt::format("adapt.quantities[{}]", i), show(e), "one of: " + allowed);
        s.tolerance_quantities.push_back(*e.value<std::string>());
      }
    }
    if (const toml::node* mn = ad.get("max_curves")) {
      const long long mc = integer(*mn, "adapt.max_curves", "an integer in [1, 10000000]");
      if (mc < 1 || mc > 10000000) throw InputError("adapt.max_curves", std::to_string(mc), "an integer in [1, 10000000]");
      s.max_curves = std::size_t(mc);
    }
  }
  return s;
}

void check_tolerance(double tol, const std::string& key) {
  if (!(tol >= 1e-9 && tol <= 0.1)) throw InputError(key, fmt::format("{}", tol), "a certified error in [1e-9, 0.1]");
}

TableSpec load_table_spec(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("--spec", path, "a readable TOML file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_table_spec(ss.str(), path);
}

}  // namespace munsat::tablegen
