#pragma once
// Runs one of the project's executables as a user would (tests of exit codes, messages, output).
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace munsat::testing {

struct CliResult {
  int exit_status = -1;  // -1: did not exit normally
  std::string out;       // stdout
  std::string err;       // stderr
};

// `binary arguments`, through the shell; stderr goes through a per-call temporary file.
inline CliResult run_cli(const std::string& binary, const std::string& arguments) {
  static std::atomic<int> counter{0};
  const std::string err_file = "/tmp/munsat_cli_stderr_" + std::to_string(getpid()) + "_" +
                               std::to_string(counter++) + ".txt";
  const std::string command = binary + " " + arguments + " 2>" + err_file;
  CliResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream err(err_file);
  std::stringstream text;
  text << err.rdbuf();
  result.err = text.str();
  std::remove(err_file.c_str());
  return result;
}

}  // namespace munsat::testing
