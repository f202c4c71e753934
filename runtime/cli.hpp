#pragma once
namespace munsat::runtime {
// The munsat-run command line (also called in-process by the tests). Returns the exit status of
// common/exit_status.hpp (0 success, 2 bad input, 3 run failed, 4 a write failed, 1 internal error),
// the message on stderr.
int run_cli(int argc, char** argv);
}  // namespace munsat::runtime
