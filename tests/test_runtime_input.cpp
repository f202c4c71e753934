// Every malformed scene gets an InputError naming the key, and munsat-run exits with status 2.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/input_error.hpp"
#include "runtime/cli.hpp"
#include "runtime/scene.hpp"

using namespace munsat;
using namespace munsat::runtime;

namespace {
const std::string kBase = R"([material]
young = 1e8
friction_deg = 30.0
[particles]
count = 50
[[stage]]
type = "generate"
[[stage]]
type = "compact"
p = 20e3
[[stage]]
type = "strain_path"
R = 1.0
)";

struct Case {
  std::string name, text, key;
  std::vector<std::string> sets;
};

int cli(const std::vector<std::string>& args) {
  std::vector<std::string> a = {"munsat-run"};
  a.insert(a.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  return run_cli(static_cast<int>(argv.size()), argv.data());
}

std::string write_tmp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("munsat_test_runtime_input_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto p = dir / (name + ".toml");
  std::ofstream(p) << text;
  return p.string();
}

std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto k = s.find(a);
  EXPECT_NE(k, std::string::npos) << a;
  return s.replace(k, a.size(), b);
}
}  // namespace

TEST(RuntimeInput, ValidSceneParsesAndOverridesApply) {
  Scene sc = parse_scene(kBase, "base", {"stage.2.rate=5.0", "material.friction_deg=20", "output.dir=out_x"});
  ASSERT_EQ(sc.stages.size(), 3u);
  EXPECT_DOUBLE_EQ(sc.stages[2].rate, 5.0);
  EXPECT_DOUBLE_EQ(sc.friction_deg, 20.0);
  EXPECT_EQ(sc.out_dir, "out_x");
  Scene d = parse_scene(default_scene_text(), "default", {});
  EXPECT_EQ(d.stages.back().type, StageType::strain_path);
  // skip drops a stage but the others keep their file numbers (for keys in messages and the CSV);
  // a stage's own damping overrides integrator.damping
  Scene k = parse_scene(kBase, "skip", {"stage.1.skip=true", "stage.2.damping=0.7"});
  ASSERT_EQ(k.stages.size(), 2u);
  EXPECT_EQ(k.stages[1].type, StageType::strain_path);
  EXPECT_EQ(k.stages[1].key, "stage.2");
  EXPECT_EQ(k.stages[1].file_index, 2);
  EXPECT_DOUBLE_EQ(k.stages[1].damping, 0.7);
  EXPECT_TRUE(std::isnan(k.stages[0].damping));
}

TEST(RuntimeInput, MalformedScenesNameTheKeyAndExitWith2) {
  const std::string two = R"([particles]
allow_overlap = false
positions = [[0.001, 0.001, 0.001, 0.0005], [0.0018, 0.001, 0.001, 0.0005]]
[cell]
size = [0.01, 0.01, 0.01]
[[stage]]
type = "stabilize"
)";
  const std::vector<Case> cases = {
      {"unknown_key", replace(kBase, "young = 1e8", "young = 1e8\nfrition_deg = 3"), "material.frition_deg", {}},
      {"unknown_section", kBase + "[materials]\ndensity = 1.0\n", "materials", {}},
      {"wrong_type", replace(kBase, "young = 1e8", "young = \"stiff\""), "material.young", {}},
      {"wrong_type_int", replace(kBase, "count = 50", "count = 50.5"), "particles.count", {}},
      {"negative_radius", replace(kBase, "count = 50", "count = 50\nradius_min = -1e-5"), "particles.radius_min", {}},
      {"negative_radius_list", replace(two, "0.0018, 0.001, 0.001, 0.0005", "0.004, 0.001, 0.001, -0.0005"),
       "particles.positions[1].r", {}},
      {"friction_90", replace(kBase, "friction_deg = 30.0", "friction_deg = 90.0"), "material.friction_deg", {}},
      {"friction_negative", replace(kBase, "friction_deg = 30.0", "friction_deg = -1.0"), "material.friction_deg", {}},
      {"stage_friction", replace(kBase, "p = 20e3", "p = 20e3\nfriction_deg = 95.0"), "stage.1.friction_deg", {}},
      {"overlap", two, "particles.positions[1]", {}},
      {"R_negative", replace(kBase, "R = 1.0", "R = -0.5"), "stage.2.R", {}},
      {"unknown_stage", replace(kBase, "type = \"compact\"", "type = \"squash\""), "stage.1.type", {}},
      {"key_of_other_stage", replace(kBase, "R = 1.0", "R = 1.0\np = 5.0"), "stage.2.p", {}},
      {"set_out_of_range", kBase, "--set stage.9.rate", {"stage.9.rate=1.0"}},
      {"set_wrong_type", kBase, "stage.2.rate", {"stage.2.rate=\"fast\""}},
      {"set_R_negative", kBase, "stage.2.R", {"stage.2.R=-1"}},
      {"not_toml", "[material\nyoung = 1", "scene", {}},
      {"no_generate", replace(kBase, "type = \"generate\"", "type = \"stabilize\""), "stage.0.type", {}},
      {"stage_damping", replace(kBase, "p = 20e3", "p = 20e3\ndamping = 1.0"), "stage.1.damping", {}},
      {"generate_damping", replace(kBase, "type = \"generate\"", "type = \"generate\"\ndamping = 0.5"),
       "stage.0.damping", {}},
      {"generate_max_steps", replace(kBase, "type = \"generate\"", "type = \"generate\"\nmax_steps = 10"),
       "stage.0.max_steps", {}},
      {"skip_not_bool", kBase, "stage.2.skip", {"stage.2.skip=1"}},
      {"skip_generate", kBase, "stage.1.type", {"stage.0.skip=true"}},
      {"porosity", replace(kBase, "type = \"generate\"", "type = \"generate\"\nporosity = 1.5"), "stage.0.porosity", {}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    try {
      parse_scene(c.text, c.name, c.sets);
      ADD_FAILURE() << "no error for " << c.name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.key()).find(c.key), std::string::npos) << e.what();
      EXPECT_FALSE(e.allowed().empty());
      EXPECT_NE(std::string(e.what()).find(c.key), std::string::npos) << e.what();
    }
    std::vector<std::string> args = {write_tmp(c.name, c.text), "-q"};
    for (const auto& s : c.sets) { args.push_back("--set"); args.push_back(s); }
    EXPECT_EQ(cli(args), 2);
  }
}

TEST(RuntimeInput, BadResumeFileExitsWith2) {
  const std::string p = write_tmp("not_a_checkpoint", "hello");
  EXPECT_EQ(cli({"--resume", p, "-q"}), 2);
  EXPECT_EQ(cli({"--resume", p + ".missing", "-q"}), 2);
  EXPECT_EQ(cli({"/nonexistent/scene.toml", "-q"}), 2);
}
