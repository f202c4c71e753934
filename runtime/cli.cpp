// The munsat-run command line: runs a DEM scene (TOML, SI units); with no scene, the embedded default scene.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <iostream>

#include "common/input_error.hpp"
#include "runtime/cli.hpp"
#include "runtime/runner.hpp"
#include "runtime/scene.hpp"

namespace munsat::runtime {
int run_cli(int argc, char** argv) {
  using namespace munsat;
  using namespace munsat::runtime;
  CLI::App app{"munsat-run: dry DEM of sphere packings in a periodic deformable cell (muUNSAT, issue 4).\n"
               "With no SCENE, runs the embedded default scene (see --print-default-scene)."};
  std::string scene_path, resume;
  std::vector<std::string> sets;
  RunOptions opt;
  bool print_default = false;
  app.add_option("scene", scene_path, "scene file (TOML, SI units)");
  app.add_option("--set", sets, "override a scene key, e.g. --set stage.2.rate=5.0 (stage index 0-based)");
  app.add_option("--resume", resume, "continue a run from a checkpoint file");
  app.add_option("--threads", opt.threads, "OpenMP threads (default: integrator.threads, then OMP_NUM_THREADS)");
  app.add_option("--stop-after", opt.stop_after, "stop at this global step and write a checkpoint");
  app.add_option("--checkpoint", opt.checkpoint_override, "checkpoint file (overrides output.dir/output.checkpoint)");
  app.add_option("--export-packing", opt.export_packing, "write the final packing (cell, x y z r) as text");
  app.add_flag("--quiet,-q", opt.quiet, "no progress lines or summary");
  app.add_flag("--print-default-scene", print_default, "print the embedded default scene and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (print_default) {
    std::fputs(default_scene_text().c_str(), stdout);
    return 0;
  }
  try {
    std::unique_ptr<Runner> r;
    if (!resume.empty()) {
      if (!scene_path.empty()) throw InputError("--resume", resume, "give either a scene or --resume, not both");
      r = Runner::from_checkpoint(resume, sets, opt);
    } else {
      Scene sc = scene_path.empty() ? parse_scene(default_scene_text(), "default scene", sets)
                                    : load_scene_file(scene_path, sets);
      r = std::make_unique<Runner>(std::move(sc), opt);
    }
    r->run();
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "munsat-run: %s\n", e.what());
    return 2;
  } catch (const FileFormatError& e) {
    std::fprintf(stderr, "munsat-run: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "munsat-run: error: %s\n", e.what());
    return 1;
  }
}
}  // namespace munsat::runtime
