// Table spec (tables/*.toml): the default spec parses; every kind of bad input is
// one InputError naming the key, the value and what is allowed.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/input_error.hpp"
#include "tablegen/table_spec.hpp"
#include "tablegen/table_writer.hpp"

using munsat::InputError;
using munsat::tablegen::parse_table_spec;

namespace {

const std::string kGood = R"(
[material]
name = "water"
surface_tension = 0.073
theta_deg = { min = 0.0, max = 60.0, count = 4 }
[grid]
ustar = { min = 1.0, max = 1000.0, count = 4 }
r = [1.0, 2.0, 5.0]
n_gap = 9
[solver]
rel_tol = 1e-10
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

// Expects an InputError whose key is `key` and whose message contains `needle`.
void expect_error(const std::string& text, const std::string& key, const std::string& needle = "") {
  try {
    parse_table_spec(text, "test.toml");
    ADD_FAILURE() << "no error for key " << key;
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_FALSE(e.allowed().empty());
  }
}

}  // namespace

TEST(TableSpec, DefaultSpecParses) {
  const auto s = munsat::tablegen::load_table_spec(std::string(MUNSAT_SOURCE_DIR) + "/tables/water_glass.toml");
  EXPECT_EQ(s.material, "water on glass");
  EXPECT_DOUBLE_EQ(s.surface_tension, 0.073);
  EXPECT_DOUBLE_EQ(s.theta_deg.front(), 0.0);
  EXPECT_GE(s.theta_deg.back(), 60.0);
  EXPECT_DOUBLE_EQ(s.ustar.front(), 1.0);
  EXPECT_DOUBLE_EQ(s.ustar.back(), 5000.0);
  EXPECT_DOUBLE_EQ(s.r.front(), 1.0);
  EXPECT_DOUBLE_EQ(s.r.back(), 10.0);
  EXPECT_GE(s.n_gap, 5);
  EXPECT_FALSE(s.text.empty());
}

TEST(TableSpec, RangesAndLists) {
  const auto s = parse_table_spec(kGood);
  ASSERT_EQ(s.theta_deg.size(), 4u);
  EXPECT_DOUBLE_EQ(s.theta_deg[1], 20.0);  // linear by default
  ASSERT_EQ(s.ustar.size(), 4u);
  EXPECT_NEAR(s.ustar[1], 10.0, 1e-12);    // geometric by default
  EXPECT_EQ(s.r, (std::vector<double>{1.0, 2.0, 5.0}));
  EXPECT_EQ(s.n_gap, 9);
  const auto lin = parse_table_spec(replace(kGood, "count = 4 }\nr", "count = 4, spacing = \"linear\" }\nr"));
  EXPECT_DOUBLE_EQ(lin.ustar[1], 334.0);
}

TEST(TableSpec, UstarFromCapillaryPressureAndRadii) {
  const auto s = parse_table_spec(replace(kGood, "ustar = { min = 1.0, max = 1000.0, count = 4 }",
      "ustar_from = { capillary_pressure_pa = [730.0, 7300.0], particle_radius_m = [1e-4, 1e-3], count = 3 }"));
  ASSERT_EQ(s.ustar.size(), 3u);
  EXPECT_NEAR(s.ustar.front(), 730.0 * 1e-4 / 0.073, 1e-9);
  EXPECT_NEAR(s.ustar.back(), 7300.0 * 1e-3 / 0.073, 1e-9);
}

TEST(TableSpec, MissingKeys) {
  expect_error(replace(kGood, "surface_tension = 0.073\n", ""), "material.surface_tension", "required");
  expect_error(replace(kGood, "n_gap = 9\n", ""), "grid.n_gap", "required");
  expect_error(replace(kGood, "r = [1.0, 2.0, 5.0]\n", ""), "grid.r", "required");
  expect_error(replace(kGood, "ustar = { min = 1.0, max = 1000.0, count = 4 }\n", ""), "grid.ustar", "required");
  expect_error(replace(kGood, "min = 0.0, max = 60.0, count = 4", "min = 0.0, max = 60.0"), "material.theta_deg.count", "required");
  expect_error("[grid]\nn_gap = 9\n", "material", "required");
}

TEST(TableSpec, MisspelledKeys) {
  expect_error(replace(kGood, "surface_tension", "surface_tensoin"), "material.surface_tensoin", "unknown key");
  expect_error(replace(kGood, "n_gap", "ngap"), "grid.ngap", "unknown key");
  expect_error(replace(kGood, "rel_tol", "reltol"), "solver.reltol", "unknown key");
  expect_error(replace(kGood, "count = 4 }\nr", "cuont = 4 }\nr"), "grid.ustar.cuont", "unknown key");
  expect_error(kGood + "\n[extra]\nx = 1\n", "extra", "unknown key");
}

TEST(TableSpec, WrongTypes) {
  expect_error(replace(kGood, "surface_tension = 0.073", "surface_tension = \"0.073\""), "material.surface_tension", "number");
  expect_error(replace(kGood, "n_gap = 9", "n_gap = 9.5"), "grid.n_gap", "integer");
  expect_error(replace(kGood, "r = [1.0, 2.0, 5.0]", "r = [1.0, \"2\", 5.0]"), "grid.r[1]", "number");
  expect_error(replace(kGood, "r = [1.0, 2.0, 5.0]", "r = 2.0"), "grid.r", "list");
  expect_error(replace(kGood, "name = \"water\"", "name = 3"), "material.name", "string");
}

TEST(TableSpec, OutOfRangeValues) {
  expect_error(replace(kGood, "r = [1.0, 2.0, 5.0]", "r = [0.5, 2.0, 5.0]"), "grid.r[0]", ">= 1");
  expect_error(replace(kGood, "min = 0.0, max = 60.0", "min = 0.0, max = 90.0"), "material.theta_deg.max", "[0, 90)");
  expect_error(replace(kGood, "min = 0.0, max = 60.0", "min = -5.0, max = 60.0"), "material.theta_deg.min", "[0, 90)");
  expect_error(replace(kGood, "ustar = { min = 1.0", "ustar = { min = 0.0"), "grid.ustar.min", "> 0");
  expect_error(replace(kGood, "ustar = { min = 1.0, max = 1000.0, count = 4 }", "ustar = [1.0, -2.0]"), "grid.ustar[1]", "> 0");
  expect_error(replace(kGood, "surface_tension = 0.073", "surface_tension = -0.073"), "material.surface_tension", "> 0");
  expect_error(replace(kGood, "n_gap = 9", "n_gap = 2"), "grid.n_gap", "[5, 2000]");
  expect_error(replace(kGood, "rel_tol = 1e-10", "rel_tol = 0.5"), "solver.rel_tol", "1e-14");
}

TEST(TableSpec, NonMonotoneAxes) {
  expect_error(replace(kGood, "r = [1.0, 2.0, 5.0]", "r = [1.0, 5.0, 2.0]"), "grid.r[2]", "strictly increasing");
  expect_error(replace(kGood, "r = [1.0, 2.0, 5.0]", "r = [1.0, 2.0, 2.0]"), "grid.r[2]", "strictly increasing");
  expect_error(replace(kGood, "min = 1.0, max = 1000.0", "min = 1000.0, max = 1.0"), "grid.ustar.max", "must be > min");
}

TEST(TableSpec, ConflictsAndSyntax) {
  expect_error(replace(kGood, "n_gap = 9", "n_gap = 9\nustar_from = { capillary_pressure_pa = [1.0, 2.0], particle_radius_m = [1e-4, 1e-3], count = 3 }"),
               "grid.ustar_from", "not both");
  expect_error("[material\nname = 1", "spec", "not valid TOML");
  EXPECT_THROW(munsat::tablegen::load_table_spec("/nonexistent/spec.toml"), InputError);
}

TEST(TableSpec, UnwritableOutput) {
  try {
    munsat::tablegen::check_output_writable("/nonexistent-dir/table.h5");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "--out");
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
  EXPECT_THROW(munsat::tablegen::check_output_writable("/tmp"), InputError);  // a directory
}
