#pragma once
namespace munsat::runtime {
// The munsat-run command line (also called in-process by the tests). Returns the exit status:
// 0 success, 2 bad input (InputError / FileFormatError, message on stderr), 1 other errors.
int run_cli(int argc, char** argv);
}  // namespace munsat::runtime
