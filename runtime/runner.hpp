#pragma once
// Runs a scene's stages on the engine. The parts live in their own files:
//   runner.cpp          the step loop, measurements and their output (CSV / HDF5 rows, progress
//                       line, final summary)
//   stages.cpp          what each stage type does: start, the controller of the cell (servo,
//                       strain path), the end test; generation of a random packing
//   output_columns.cpp  the output columns (CSV, HDF5, documentation)
//   vtk_output.cpp      VTK frames
//   checkpoint.cpp      checkpoints (atomic) and resume
#include <atomic>
#include <cstdint>
#include <functional>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/atomic_file.hpp"
#include "runtime/engine.hpp"
#include "runtime/hdf5_series.hpp"
#include "runtime/measure.hpp"
#include "runtime/scene.hpp"
#include "runtime/stage_eta.hpp"
#include "runtime/wet_coupling.hpp"

namespace munsat::runtime {

struct RunOptions {
  int threads = 0;                 // 0: scene's integrator.threads, then OpenMP default
  std::int64_t stop_after = -1;    // stop (with a checkpoint) when the global step reaches this
  // Stop (with a checkpoint) once the stage with this [[stage]] index, or the first later one not
  // skipped, has run its first step. Resumed with --set, the stages after it may differ: one
  // preparation, several tests branched from it, each bitwise the run it would have been alone.
  int stop_in_stage = -1;
  bool quiet = false;              // no progress / summary on stdout
  std::string checkpoint_override; // write checkpoints here instead of output.checkpoint
  std::string export_packing;      // write the final packing as text (cell + x y z r) here
  // Checked once per step, where stop_after is: once it reads true the run stops the same way
  // (checkpoint, run() returns 1). Set from a signal handler or another thread.
  const std::atomic<bool>* stop_request = nullptr;
  // Called with every output row, after the row is written (CSV / HDF5); an exception it throws
  // ends the run.
  std::function<void(const Measure&)> on_row;
  std::string base_dir;            // directory the scene's relative paths refer to ("": the current one)
  bool pair_forces = false;        // keep each contact's force (Pairs::out) current in passes with sums
};

struct StageState {
  std::int32_t index = 0;
  bool started = false;
  std::int64_t stage_step = 0;
  Vec3 eps = Vec3::Zero();
  double target_p = 0.0;     // servo target (compact / stabilize)
  double lateral = 0.0;      // triaxial lateral stress
  double last_p_target = 0.0;
  bool finished_all = false;
};

class Runner {
 public:
  Runner(Scene scene, RunOptions opt);
  // Restores a checkpoint; overrides (if any) are applied to the stored scene text.
  static std::unique_ptr<Runner> from_checkpoint(const std::string& path, const std::vector<std::string>& overrides,
                                                 RunOptions opt);
  // Runs until every stage is done (returns 0) or stop_after / stop_in_stage is reached (returns 1).
  int run();

  Engine eng;
  Scene sc;
  RunOptions opt;
  StageState st;
  std::mt19937_64 rng;
  std::int64_t vtk_frame = 0;
  std::vector<double> frame_times;
  std::string base_dir;              // absolute; output.dir and material.table are resolved against it
  std::uint64_t csv_bytes = 0;       // bytes of the CSV time series written so far
  std::uint64_t hdf5_rows = 0;       // rows of the HDF5 time series written so far
  std::string table_digest() const;  // content digest of the capillary table ("" dry)

  Measure measure();
  void write_checkpoint(const std::string& path) const;  // runtime/checkpoint.hpp
  std::string checkpoint_path() const;
  void write_vtk();
  void export_packing(const std::string& path) const;
  const std::vector<Measure>& stage_ends() const { return stage_ends_; }
  // The capillary table of a wet scene (null for a dry scene: no table is loaded).
  const WetCoupling* wet() const { return wet_.get(); }

 private:
  void init_particles();
  void generate(const StageSpec& s);
  void start_stage();
  bool stage_done(const StageSpec& s);
  bool strain_target_reached(const StageSpec& s) const;  // strain_path / triaxial: the stage's strain
  void control(const StageSpec& s);
  void servo_axis(int k, double target, const StageSpec& s);
  void write_row(const Measure& m);    // the files, then opt.on_row
  void write_files(const Measure& m);  // CSV and HDF5 rows
  void progress(const StageSpec& s, bool force);
  std::unique_ptr<AppendFile> csv_;
  std::unique_ptr<Hdf5Series> h5_;
  bool csv_header_needed_ = true;
  bool resumed_ = false;
  bool dt_checked_ = false;  // the time-step warning is given once
  double wall0_ = 0.0, last_progress_ = 0.0, stage_wall0_ = 0.0;
  ConvergenceEta eta_;  // the progress lines' ETA of stages without a fixed end
  std::int64_t stage_step0_ = 0;
  // steady-state timing: the wall clock at the end of the stage's 20th step (0 until then) and of
  // its latest step (the stage-end force pass and measurement come after it and are not timed)
  double stage_wall20_ = 0.0, stage_wall_last_ = 0.0;
  std::int64_t step_at_progress_ = 0;
  std::vector<Measure> stage_ends_;
  std::unique_ptr<WetCoupling> wet_;
  void init_wet();
  void print_stage_end(const StageSpec& s, const Measure& m);
  void print_summary(const char* simd, const std::string& checkpoint);
};

std::string path_join(const std::string& dir, const std::string& file);

}  // namespace munsat::runtime
