// munsat-run under faults: kill -9 at random moments then --resume (from another working
// directory) gives every output file byte for byte as the uninterrupted run; corrupted
// checkpoints are refused; a full disk at each kind of output ends with exit status 4 naming the
// file, the last good checkpoint intact; blow-up scenes stop at once with exit status 3.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "runtime/checkpoint.hpp"
#include "runtime/runner.hpp"
#include "runtime/scene.hpp"
#include "tests/cli_runner.hpp"
#include "tests/fault_support.hpp"
#include "tests/wet_test_support.hpp"

namespace fs = std::filesystem;
using munsat::testing::CliResult;

namespace {

const std::string kExe = std::string(MUNSAT_BINARY_DIR) + "/runtime/munsat-run";

fs::path dir() {
  static const fs::path d = fs::temp_directory_path() / ("munsat_test_run_faults_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

// A small wet run with every kind of output: CSV, HDF5 series, VTU/PVD frames, checkpoints.
std::string wet_scene() {
  return R"([material]
friction_deg = 30.0
surface_tension = 0.073
contact_angle = 0.0
table = ")" + wet_test::table_path() + R"("
[particles]
count = 300
[integrator]
threads = 1
[output]
dir = "out"
every = 20
csv = "series.csv"
hdf5 = "series.h5"
vtk_every = 150
checkpoint = "ck.bin"
checkpoint_every = 60
progress_interval = 0
[[stage]]
type = "generate"
porosity = 0.68
seed = 3
[[stage]]
type = "compact"
p = 20.0e3
friction_deg = 0.0
max_rate = 2500.0
max_steps = 700
[[stage]]
type = "wet"
u_c = 116800.0
p = 20.0e3
max_steps = 200
[[stage]]
type = "strain_path"
R = 1.0
rate = 50.0
target = 1.0
max_steps = 300
)";
}

std::map<std::string, std::vector<char>> files_of(const fs::path& d) {
  std::map<std::string, std::vector<char>> m;
  for (const auto& e : fs::directory_iterator(d))
    if (e.is_regular_file()) m[e.path().filename().string()] = munsat::testing::read_bytes(e.path().string());
  return m;
}

void expect_same_files(const fs::path& ref, const fs::path& got, const std::string& what) {
  const auto a = files_of(ref), b = files_of(got);
  std::vector<std::string> na, nb;
  for (const auto& [k, v] : a) na.push_back(k);
  for (const auto& [k, v] : b) nb.push_back(k);
  EXPECT_EQ(na, nb) << what;
  for (const auto& [k, v] : a) {
    if (!b.count(k)) continue;
    EXPECT_TRUE(v == b.at(k)) << what << ": " << k << " differs (" << v.size() << " vs " << b.at(k).size() << " bytes)";
  }
}

// The uninterrupted run, in work/out, moved to work/ref.
const fs::path& reference(const fs::path& work, const std::string& scene) {
  static fs::path ref;
  if (ref.empty()) {
    fs::create_directories(work);
    std::ofstream(work / "scene.toml") << scene;
    const CliResult r = munsat::testing::run_cli("cd " + work.string() + " && " + kExe, "scene.toml --quiet");
    EXPECT_EQ(r.exit_status, 0) << r.err;
    ref = work / "ref";
    fs::remove_all(ref);
    fs::rename(work / "out", ref);
  }
  return ref;
}

}  // namespace

TEST(RunFaults, KillNineAtRandomMomentsThenResumeIsByteIdentical) {
  const fs::path work = dir() / "kill";
  const std::string scene = wet_scene();
  const fs::path& ref = reference(work, scene);
  // The uninterrupted run's wall time sets the range of the kill moments.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(munsat::testing::run_cli("cd " + work.string() + " && " + kExe, "scene.toml --quiet").exit_status, 0);
  const double wall_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  expect_same_files(ref, work / "out", "a second uninterrupted run");
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> moment(0.0, 1.0);
  const fs::path elsewhere = dir() / "elsewhere";
  fs::create_directories(elsewhere);
  int kills = 0;
  for (int round = 0; round < 10 && (round < 3 || kills < 4); ++round) {
    fs::remove_all(work / "out");
    // Killed once or more, each time resumed from the last checkpoint (from another directory).
    bool done = false;
    for (int attempt = 0; attempt < 8 && !done; ++attempt) {
      const bool have_checkpoint = fs::exists(work / "out" / "ck.bin");
      std::vector<std::string> argv{"/bin/sh", "-c",
                                    have_checkpoint ? "cd " + elsewhere.string() + " && exec " + kExe + " --resume " +
                                                          (work / "out" / "ck.bin").string() + " --quiet"
                                                    : "cd " + work.string() + " && exec " + kExe + " scene.toml --quiet"};
      int status = -1;
      const auto delay = std::chrono::microseconds(long(moment(rng) * wall_us * (attempt < 2 ? 1.0 : 4.0)));
      if (munsat::testing::kill_after(argv, delay, (dir() / "kill.log").string(), &status)) {
        ++kills;
      } else {
        ASSERT_EQ(status, 0) << munsat::testing::read_bytes((dir() / "kill.log").string()).data();
        done = true;
      }
    }
    ASSERT_TRUE(done);
    expect_same_files(ref, work / "out", "round " + std::to_string(round));
  }
  EXPECT_GE(kills, 3);
}

// A kill after the final checkpoint is written leaves a finished run: resuming it writes nothing again.
TEST(RunFaults, ResumeFromTheFinalCheckpointRewritesNothing) {
  const fs::path work = dir() / "kill";
  const std::string scene = wet_scene();
  const fs::path& ref = reference(work, scene);
  fs::remove_all(work / "out");
  ASSERT_EQ(munsat::testing::run_cli("cd " + work.string() + " && " + kExe, "scene.toml --quiet").exit_status, 0);
  const fs::path elsewhere = dir() / "elsewhere";
  fs::create_directories(elsewhere);
  const CliResult r = munsat::testing::run_cli("cd " + elsewhere.string() + " && " + kExe,
                                               "--resume " + (work / "out" / "ck.bin").string() + " --quiet");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  expect_same_files(ref, work / "out", "resumed after the end");
}

namespace {

CliResult run_in(const fs::path& cwd, const std::string& args) {
  fs::create_directories(cwd);
  return munsat::testing::run_cli("cd " + cwd.string() + " && " + kExe, args);
}

// A small dry run stopped at step 60 with a checkpoint; its path.
std::string dry_checkpoint(const fs::path& cwd) {
  const CliResult r = run_in(cwd, "--set particles.count=200 --set output.dir=\\\"out\\\" --stop-after 60 --quiet");
  EXPECT_EQ(r.exit_status, 0) << r.err;
  return (cwd / "out" / "checkpoint.bin").string();
}

std::uint32_t crc32_of(const std::vector<char>& b, std::size_t n) {
  return static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(b.data()), uInt(n)));
}

}  // namespace

// A sample of the 1,000-case run of bench/faults: every single-byte change of a checkpoint is
// refused (its crc32 no longer matches); with the checksum recomputed after the change (a file
// written by another build, or crafted), the structural checks refuse it or it resumes: never a crash.
TEST(RunFaults, CorruptedCheckpointsAreRefusedNeverACrash) {
  const fs::path cwd = dir() / "corrupt";
  const std::string good_path = dry_checkpoint(cwd);
  const std::vector<char> good = munsat::testing::read_bytes(good_path);
  ASSERT_GT(good.size(), 1000u);
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::size_t> pos(0, good.size() - 1);
  std::uniform_int_distribution<int> flip(1, 255);
  const std::string bad = (cwd / "bad.bin").string();
  const std::string resume = "--resume " + bad + " --stop-after 61 --checkpoint " + (cwd / "next.bin").string() + " --quiet";
  for (int k = 0; k < 25; ++k) {
    std::vector<char> b = good;
    const std::size_t at = pos(rng);
    b[at] = char(b[at] ^ flip(rng));
    munsat::testing::write_bytes(bad, b);
    const CliResult r = run_in(cwd, resume);
    EXPECT_EQ(r.exit_status, 2) << "byte " << at << ": " << r.err;
    EXPECT_NE(r.err.find("bad.bin"), std::string::npos) << r.err;
  }
  // Content bytes changed and the crc32 trailer recomputed: past the checksum, into the checks.
  std::uniform_int_distribution<std::size_t> content(8, good.size() - 13);
  int refused = 0;
  for (int k = 0; k < 40; ++k) {
    std::vector<char> b = good;
    const std::size_t at = content(rng);
    b[at] = char(b[at] ^ flip(rng));
    const std::uint32_t c = crc32_of(b, b.size() - 4);
    std::memcpy(b.data() + b.size() - 4, &c, 4);
    munsat::testing::write_bytes(bad, b);
    const CliResult r = run_in(cwd, resume);
    EXPECT_TRUE(r.exit_status == 0 || r.exit_status == 2 || r.exit_status == 3) << "byte " << at << ": exit "
                                                                              << r.exit_status << " " << r.err;
    refused += r.exit_status == 2;
  }
  EXPECT_GT(refused, 0);
}

TEST(RunFaults, SetWithResumeChangesOnlyTheDocumentedKeys) {
  const fs::path cwd = dir() / "set";
  const std::string ck = dry_checkpoint(cwd);  // step 60: stage 1 (compact) running
  const std::string next = " --stop-after 62 --checkpoint " + (cwd / "n.bin").string() + " --quiet";
  for (const char* ok : {"integrator.threads=1", "output.progress_interval=0", "output.checkpoint_every=10",
                         "stage.3.rate=5.0"})
    EXPECT_EQ(run_in(cwd, "--resume " + ck + " --set " + ok + next).exit_status, 0) << ok;
  for (const char* refused : {"material.young=2e8", "material.friction_deg=10", "stage.1.p=30e3", "integrator.dt=1e-9",
                              "output.dir=\\\"elsewhere\\\""}) {
    const CliResult r = run_in(cwd, "--resume " + ck + " --set " + refused + next);
    EXPECT_EQ(r.exit_status, 2) << refused;
    const std::string key = std::string(refused).substr(0, std::string(refused).find('='));
    EXPECT_NE(r.err.find("invalid --set " + key), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("with --resume only"), std::string::npos) << r.err;
  }
}

TEST(RunFaults, ResumeWithAnotherTableIsRefusedNamingBoth) {
  const fs::path cwd = dir() / "table";
  fs::create_directories(cwd);
  const fs::path table = cwd / "t.h5";
  fs::copy_file(wet_test::table_path(), table, fs::copy_options::overwrite_existing);
  std::string scene = wet_scene();
  scene.replace(scene.find(wet_test::table_path()), wet_test::table_path().size(), "t.h5");
  std::ofstream(cwd / "scene.toml") << scene;
  ASSERT_EQ(run_in(cwd, "scene.toml --stop-after 100 --quiet").exit_status, 0);
  // The same path, other content: a table with one gap node fewer.
  std::string spec = wet_test::kSpec;
  spec.replace(spec.find("n_gap = 13"), 10, "n_gap = 12");
  std::ofstream(cwd / "other.toml") << spec;
  ASSERT_EQ(munsat::testing::run_cli(std::string(MUNSAT_BINARY_DIR) + "/tablegen/munsat-tablegen",
                                     "generate --quiet --spec " + (cwd / "other.toml").string() + " --out " + table.string())
                .exit_status,
            0);
  const CliResult r = run_in(dir(), "--resume " + (cwd / "out" / "ck.bin").string() + " --quiet");
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_NE(r.err.find("invalid material.table = " + table.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("differs from crc32:"), std::string::npos) << r.err;
}

// Dry with integrator.dt = 1 s, wet with 1e-3 s: exit status 3 at the step where the state first
// stops being finite or resolved; the step before, the state is finite (a checkpoint taken there
// passes the resume's checks).
TEST(RunFaults, BlowUpScenesStopAtOnceWithStatusThree) {
  const fs::path cwd = dir() / "blowup";
  std::ofstream(cwd.string() + "_wet.toml") << wet_scene();
  struct Case {
    std::string args;
  } cases[] = {{"--set particles.count=200 --set integrator.dt=1 --set output.dir=\\\"dry\\\""},
               {cwd.string() + "_wet.toml --set integrator.dt=1e-3 --set output.dir=\\\"wet\\\""}};
  for (const auto& c : cases) {
    const CliResult r = run_in(cwd, c.args + " --quiet");
    ASSERT_EQ(r.exit_status, 3) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find("health check: the run blew up at step "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("integrator.dt = "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("times the critical time step"), std::string::npos) << r.err;
    EXPECT_TRUE(r.err.find("particle") != std::string::npos || r.err.find("the cell") != std::string::npos) << r.err;
    const std::size_t at = r.err.find("blew up at step ") + 16;
    const long step = std::stol(r.err.substr(at));
    ASSERT_GT(step, 0);
    const std::string ck = (cwd / "before.bin").string();
    const CliResult before = run_in(cwd, c.args + " --stop-after " + std::to_string(step - 1) + " --checkpoint " + ck + " --quiet");
    ASSERT_EQ(before.exit_status, 0) << before.err;
    const CliResult check = run_in(cwd, "--resume " + ck + " --stop-after " + std::to_string(step - 1) + " --quiet");
    EXPECT_EQ(check.exit_status, 0) << "the state one step before the stop is not finite: " << check.err;
  }
}

// A checkpoint that is whole: its end marker and crc32 trailer match its content.
bool complete_checkpoint(const std::string& path) {
  const std::vector<char> b = munsat::testing::read_bytes(path);
  if (b.size() < 24 || std::string(b.end() - 12, b.end() - 4) != "MUNSATCP") return false;
  std::uint32_t stored = 0;
  std::memcpy(&stored, b.data() + b.size() - 4, 4);
  return stored == crc32_of(b, b.size() - 4);
}

// A full disk at each kind of output: exit status 4, the file named, the last good checkpoint
// (elsewhere, or the previous one beside the failed write) intact and resumable.
TEST(RunFaults, FullDiskAtEachOutputFailsNamingTheFile) {
  const fs::path cwd = dir() / "disk";
  fs::create_directories(cwd);
  std::ofstream(cwd / "scene.toml") << wet_scene();
  struct Case {
    std::string sets, file;
    std::size_t disk_bytes;  // about half what the run writes of this output
  } cases[] = {
      {"--set output.hdf5=\\\"\\\" --set output.vtk_every=0", "series.csv", 32768},
      {"--set output.csv=\\\"\\\" --set output.vtk_every=0", "series.h5", 65536},
      {"--set output.csv=\\\"\\\" --set output.hdf5=\\\"\\\" --set output.vtk_every=50", "_0000", 131072},
  };
  for (const auto& c : cases) {
    munsat::testing::TinyDisk disk(cwd / "tiny", c.disk_bytes);
    const std::string good = (cwd / "good.bin").string();
    fs::remove(good);
    const CliResult r = munsat::testing::run_cli(
        "cd " + cwd.string() + " && " + disk.prefix() + kExe,
        "scene.toml " + c.sets + " --set output.dir=\\\"" + disk.dir().string() + "\\\" --set output.checkpoint_every=20 "
        "--checkpoint " + good + " --quiet");
    EXPECT_EQ(r.exit_status, 4) << c.file << ": " << r.err;
    EXPECT_NE(r.err.find("write failed: " + disk.dir().string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
    if (fs::exists(good)) {
      EXPECT_TRUE(complete_checkpoint(good)) << c.file;
    }
  }
  // The checkpoint itself: room for one checkpoint, not for the next one beside it.
  const std::size_t ck_size = munsat::testing::read_bytes(dry_checkpoint(cwd / "size")).size();
  munsat::testing::TinyDisk disk(cwd / "tiny_ck", ck_size + ck_size / 2 + 4096);
  if (!disk.mounted()) GTEST_SKIP() << "no tmpfs: a file-size limit cannot leave room for exactly one checkpoint";
  const CliResult r = run_in(cwd, "--set particles.count=200 --set output.csv=\\\"\\\" --set output.dir=\\\"" +
                                      disk.dir().string() + "\\\" --set output.checkpoint_every=30 --quiet");
  EXPECT_EQ(r.exit_status, 4) << r.err;
  EXPECT_NE(r.err.find("checkpoint.bin.tmp"), std::string::npos) << r.err;
  const std::string last = (disk.dir() / "checkpoint.bin").string();
  ASSERT_TRUE(fs::exists(last));
  EXPECT_FALSE(fs::exists(last + ".tmp"));
  const CliResult resumed = run_in(cwd, "--resume " + last + " --stop-after 1 --checkpoint " + (cwd / "y.bin").string() + " --quiet");
  EXPECT_EQ(resumed.exit_status, 0) << "the last good checkpoint does not resume: " << resumed.err;
}

// Checkpoints with a valid checksum but an inconsistent state (written by a buggy build, or
// crafted): each is refused with exit status 2 naming what is wrong, before anything indexes it.
TEST(RunFaults, InconsistentCheckpointsAreRefusedNamingTheProblem) {
  using namespace munsat::runtime;
  const fs::path cwd = dir() / "inconsistent";
  fs::create_directories(cwd);
  const fs::path old = fs::current_path();
  fs::current_path(cwd);
  RunOptions opt;
  opt.quiet = true;
  opt.stop_after = 60;
  opt.threads = 1;
  Runner r(parse_scene(default_scene_text(), "default", {"particles.count=200", "output.csv=\"\""}), opt);
  r.run();
  fs::current_path(old);
  ASSERT_GT(r.eng.pairs.size(), 10u);
  struct Case {
    const char* name;
    std::function<void(Runner&)> spoil;
    const char* message;
  } cases[] = {
      {"pair index", [](Runner& x) { x.eng.pairs.j[3] = 100000; }, "pairs[3]: particle indices ("},
      {"array length", [](Runner& x) { x.eng.pairs.kn.pop_back(); }, "pairs.kn: length"},
      {"NaN position", [](Runner& x) { x.eng.edit_particles().s[1][7] = std::nan(""); }, "positions.y[7]: value nan is not finite"},
      {"negative radius", [](Runner& x) { x.eng.edit_particles().r[5] = -1e-5; }, "radii[5]: value -1e-05 is not > 0"},
      {"repeated id", [](Runner& x) { x.eng.edit_particles().id[2] = x.eng.particles().id[1]; }, "particle ids[2]"},
  };
  for (const auto& c : cases) {
    const Engine saved = r.eng;
    c.spoil(r);
    const std::string ck = (cwd / "spoiled.bin").string();
    write_checkpoint(r, ck);
    r.eng = saved;
    const CliResult res = run_in(cwd, "--resume " + ck + " --quiet");
    EXPECT_EQ(res.exit_status, 2) << c.name << ": " << res.err;
    EXPECT_NE(res.err.find(c.message), std::string::npos) << c.name << ": " << res.err;
    EXPECT_NE(res.err.find("inconsistent checkpoint"), std::string::npos) << res.err;
  }
}
