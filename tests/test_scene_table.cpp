// Tables made on demand for a wet scene (material.table omitted or "auto"): built once into the
// cache, reused by a second run, rebuilt for a changed theta or u_c, rebuilt (never trusted) when
// the cached file is corrupt; the table meets its tolerance against direct solves; a Runner
// with no table file sets up its wet stage from such a table.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/table_lookup.hpp"
#include "common/table_reader.hpp"
#include "runtime/runner.hpp"
#include "runtime/scene.hpp"
#include "runtime/scene_table.hpp"
#include "tablegen/bridge_family.hpp"

namespace fs = std::filesystem;
using munsat::SceneTableRequest;

namespace {

fs::path cache() {
  static const fs::path d = fs::temp_directory_path() / ("munsat_test_scene_table_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

// The default wet scene's radii, one u_c; a looser tolerance than the default keeps the test fast.
SceneTableRequest request(double theta = 20.0, double u_c = 20.0e3) {
  return SceneTableRequest{0.073, theta, 11.875e-6, 13.125e-6, {u_c}, 1e-4};
}

}  // namespace

TEST(SceneTable, BuiltOnceReusedRebuiltWhenItsSceneChanges) {
  const auto first = munsat::scene_table(request(), cache().string());
  EXPECT_TRUE(first.built);
  ASSERT_TRUE(fs::exists(first.path));
  const munsat::TableData t = munsat::read_table(first.path);
  ASSERT_TRUE(t.cert.present);
  EXPECT_TRUE(t.cert.converged);
  EXPECT_LE(t.cert.bound()[munsat::certificate::kForce], 1e-4);
  EXPECT_EQ(t.n_t(), 1u);  // exactly the scene's theta

  const auto second = munsat::scene_table(request(), cache().string());
  EXPECT_FALSE(second.built);
  EXPECT_EQ(second.path, first.path);

  const auto theta = munsat::scene_table(request(25.0), cache().string());
  EXPECT_TRUE(theta.built);
  EXPECT_NE(theta.path, first.path);
  const auto uc = munsat::scene_table(request(20.0, 30.0e3), cache().string());
  EXPECT_TRUE(uc.built);
  EXPECT_NE(uc.path, first.path);
  EXPECT_NE(uc.path, theta.path);

  // The table against direct solves of the scene's own pairs (not a node of the table).
  const auto req = request();
  munsat::SceneLookup::Scene sc{req.surface_tension, req.contact_angle_deg, req.u_c[0], req.radius_min, req.radius_max};
  const munsat::SceneLookup lookup(first.path, sc);
  const double r1 = 12.0e-6, r2 = 12.9e-6, ustar = req.u_c[0] * r2 / req.surface_tension;
  const munsat::PairBridge pb = lookup.pair(r1, r2);
  munsat::tablegen::BridgeFamily fam({r2 / r1, req.contact_angle_deg, ustar});
  const double certified = lookup.slice().certified_error()[munsat::certificate::kForce];
  for (double f : {0.0, 0.3, 0.7, 0.99, 0.9999}) {
    const double gap = f * fam.rupture_gap();
    const auto d = fam.stable_at_gap(gap);
    ASSERT_TRUE(d);
    EXPECT_LE(std::abs(pb.force_star(gap) - d->force) / d->force, 2.0 * certified) << "gap fraction " << f;
  }
}

TEST(SceneTable, CorruptOrTruncatedCacheEntryIsRebuilt) {
  const fs::path dir = cache() / "corrupt";
  const auto good = munsat::scene_table(request(), dir.string());
  const auto size = fs::file_size(good.path);
  {  // flip bytes in the middle of the file
    std::fstream f(good.path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(size / 2));
    const char junk[16] = {'m', 'u', 'n', 's', 'a', 't', 0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
    f.write(junk, sizeof junk);
  }
  const auto again = munsat::scene_table(request(), dir.string());
  EXPECT_TRUE(again.built);
  EXPECT_FALSE(again.rebuilt_because.empty());
  EXPECT_NO_THROW(munsat::read_table(again.path));
  fs::resize_file(again.path, size / 3);
  const auto third = munsat::scene_table(request(), dir.string());
  EXPECT_TRUE(third.built);
  EXPECT_FALSE(third.rebuilt_because.empty());
  EXPECT_NO_THROW(munsat::read_table(third.path));
  const auto fourth = munsat::scene_table(request(), dir.string());
  EXPECT_FALSE(fourth.built);
}

TEST(SceneTable, RunnerWithoutATableFileMakesOne) {
  ::setenv("MUNSAT_TABLE_CACHE", (cache() / "runner").c_str(), 1);
  const std::string scene = R"([material]
contact_angle = 20.0
table_tolerance = 1e-4
[particles]
count = 20
radius_min = 11.875e-6
radius_max = 13.125e-6
[[stage]]
type = "generate"
porosity = 0.8
seed = 3
[[stage]]
type = "wet"
u_c = 20.0e3
)";
  munsat::runtime::RunOptions quiet;
  quiet.quiet = true;
  EXPECT_NO_THROW({ munsat::runtime::Runner r(munsat::runtime::parse_scene(scene, "auto", {}), quiet); });
  EXPECT_FALSE(fs::is_empty(cache() / "runner"));
  ::unsetenv("MUNSAT_TABLE_CACHE");
}
