// The munsat-run command line: runs a DEM scene (TOML, SI units); with no scene, the embedded default scene.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "common/exit_status.hpp"
#include "common/input_error.hpp"
#include "common/memory_guard.hpp"
#include "runtime/cli.hpp"
#include "runtime/output_columns.hpp"
#include "runtime/runner.hpp"
#include "runtime/scene.hpp"

namespace munsat::runtime {
namespace {

// A file-name option must not swallow the next option ("--checkpoint --quiet").
const CLI::Validator kNotAnOption(
    [](const std::string& v) {
      return v.rfind("-", 0) == 0 ? "expected a file name, got an option (" + v + "): is the file name missing?"
                                  : std::string();
    },
    "FILE");

// output.dir must exist or be creatable, and be writable: checked before any output is opened.
void check_output_dir(const std::string& dir_key, const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path d = dir.empty() ? fs::path(".") : fs::path(dir);
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec) throw InputError(dir_key, dir, "a directory that can be created: " + ec.message());
  if (!fs::is_directory(d, ec)) throw InputError(dir_key, dir, "is not a directory");
  // A probe file, not access(): root passes access() on a read-only file system.
  const fs::path probe = d / (".munsat-write-probe-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) throw InputError(dir_key, dir, std::string("a writable directory: ") + std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

// Memory of a run, per particle: state arrays, neighbour list and contact/bridge history of a dense
// wet packing (measured peak ~0.5 kB per particle in a gas, a few times more in dense packings).
constexpr double kBytesPerParticle = 2048.0;

void check_scene_memory(const Scene& sc) {
  const double n = sc.positions.empty() ? double(sc.count) : double(sc.positions.size());
  check_memory(sc.positions.empty() ? "particles.count" : "particles", fmt::format("{}", n), n * kBytesPerParticle,
               fmt::format("a run of {} particles", n));
}

}  // namespace

std::unique_ptr<Runner> prepare_runner(Scene sc, RunOptions opt) {
  check_scene_memory(sc);
  check_output_dir("output.dir", sc.out_dir);
  return std::make_unique<Runner>(std::move(sc), std::move(opt));
}

int run_cli(int argc, char** argv) {
  using namespace munsat;
  using namespace munsat::runtime;
  CLI::App app{"munsat-run: DEM of dry and wet sphere packings in a periodic deformable cell (muUNSAT).\n"
               "With no SCENE, runs the embedded default scene (see --print-default-scene)."};
  std::string scene_path, resume;
  std::vector<std::string> sets;
  RunOptions opt;
  bool print_default = false, print_columns = false;
  app.add_option("scene", scene_path, "scene file (TOML, SI units)");
  app.add_option("--set", sets, "override a scene key, e.g. --set stage.2.rate=5.0 (stage index 0-based)");
  app.add_option("--resume", resume, "continue a run from a checkpoint file")->check(kNotAnOption);
  app.add_option("--threads", opt.threads, "OpenMP threads (default: integrator.threads, then OMP_NUM_THREADS)")
      ->check(CLI::Range(1, 4096));
  app.add_option("--stop-after", opt.stop_after, "stop at this global step and write a checkpoint")
      ->check(CLI::Range(std::int64_t{0}, INT64_MAX));
  app.add_option("--stop-in-stage", opt.stop_in_stage,
                 "stop with a checkpoint after the first step of stage N ([[stage]] index); --resume it with --set "
                 "on later stages to branch several tests from one preparation")
      ->check(CLI::Range(0, 1 << 30));
  app.add_option("--checkpoint", opt.checkpoint_override, "checkpoint file (overrides output.dir/output.checkpoint)")
      ->check(kNotAnOption);
  app.add_option("--export-packing", opt.export_packing, "write the final packing (cell, x y z r) as text")
      ->check(kNotAnOption);
  app.add_flag("--quiet,-q", opt.quiet, "no progress lines or summary");
  app.add_flag("--print-default-scene", print_default, "print the embedded default scene and exit");
  app.add_flag("--print-columns", print_columns, "print the output columns (CSV, HDF5) as a Markdown table and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help is an "error" of status 0; every other parse error is bad input.
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  if (print_default) {
    std::fputs(default_scene_text().c_str(), stdout);
    return 0;
  }
  if (print_columns) {
    std::fputs(column_table_markdown().c_str(), stdout);
    return 0;
  }
  try {
    std::unique_ptr<Runner> r;
    if (!resume.empty()) {
      if (!scene_path.empty()) throw InputError("--resume", resume, "give either a scene or --resume, not both");
      r = Runner::from_checkpoint(resume, sets, opt);
    } else {
      r = prepare_runner(scene_path.empty() ? parse_scene(default_scene_text(), "default scene", sets)
                                            : load_scene_file(scene_path, sets),
                         opt);
    }
    r->run();
    return kExitOk;
  } catch (const InputError& e) {
    std::fprintf(stderr, "munsat-run: %s\n", e.what());
    return kExitBadInput;
  } catch (const FileFormatError& e) {
    std::fprintf(stderr, "munsat-run: %s\n", e.what());
    return kExitBadInput;
  } catch (const IoError& e) {
    std::fprintf(stderr, "munsat-run: write failed: %s\n", e.what());
    return kExitIoFailed;
  } catch (const RunFailure& e) {
    std::fprintf(stderr, "munsat-run: %s\n", e.what());
    return kExitRunFailed;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "munsat-run: out of memory\n");
    return kExitRunFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "munsat-run: internal error: %s\n", e.what());
    return kExitInternal;
  }
}
}  // namespace munsat::runtime
