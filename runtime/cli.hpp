#pragma once
#include <memory>

#include "runtime/runner.hpp"

namespace munsat::runtime {
// The runner of a parsed scene after munsat-run's checks (memory for the particle count, a
// writable output.dir), made before any output is opened. Also used by the Python module.
std::unique_ptr<Runner> prepare_runner(Scene sc, RunOptions opt);

// The munsat-run command line (also called in-process by the tests). Returns the exit status of
// common/exit_status.hpp (0 success, 2 bad input, 3 run failed, 4 a write failed, 1 internal error),
// the message on stderr.
int run_cli(int argc, char** argv);
}  // namespace munsat::runtime
