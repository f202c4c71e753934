#pragma once
// Exit statuses of munsat-run and munsat-tablegen (the table in README.md "Exit statuses"), and the
// exceptions that map to them. main() catches them; nothing else calls exit().
#include <stdexcept>
#include <string>

namespace munsat {

enum ExitStatus : int {
  kExitOk = 0,
  kExitInternal = 1,     // an unexpected error (a bug): please report it
  kExitBadInput = 2,     // bad option, scene, spec, table, packing or checkpoint (InputError, FileFormatError)
  kExitRunFailed = 3,    // the computation failed: the DEM health check stopped the run, or the solver failed
  kExitIoFailed = 4,     // a write failed (full disk, permissions changed, ...): the file and the system error named
};

// A write (or the rename/sync that completes it) failed. what() names the file and the system error.
class IoError : public std::runtime_error {
 public:
  IoError(const std::string& file, const std::string& problem) : std::runtime_error(file + ": " + problem) {}
};

// The computation itself failed (non-finite state, solver failure): what() says where and what to change.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace munsat
