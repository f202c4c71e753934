#include "runtime/omp_wait.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace munsat::runtime {

namespace {
// Under valgrind /proc/self/exe is valgrind's tool, not munsat-run: no re-execution there (its
// preload library is in LD_PRELOAD).
bool under_valgrind() {
  const char* pre = std::getenv("LD_PRELOAD");
  return pre && std::strstr(pre, "vgpreload") != nullptr;
}
}  // namespace

void choose_omp_wait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT") || std::getenv(kGuard)) return;
  if (under_valgrind()) return;
  if (setenv("GOMP_SPINCOUNT", kSpinCount, 1) != 0 || setenv(kGuard, "1", 1) != 0) {
    unsetenv("GOMP_SPINCOUNT");
    unsetenv(kGuard);
    return;
  }
  execv("/proc/self/exe", argv);
  // no /proc, or the file is gone: run on with libgomp's default and the user's environment
  unsetenv("GOMP_SPINCOUNT");
  unsetenv(kGuard);
}

const char* omp_wait_description() {
  static const std::string d = [] {
    const char* policy = std::getenv("OMP_WAIT_POLICY");
    const char* spin = std::getenv("GOMP_SPINCOUNT");
    const char* guard = std::getenv(kGuard);
    std::string s;
    if (policy) s = std::string("OMP_WAIT_POLICY=") + policy;
    if (spin) {
      if (!s.empty()) s += ", ";
      s += std::string("GOMP_SPINCOUNT=") + spin;
      if (guard && !policy && std::string(spin) == kSpinCount) s += " (munsat-run's default)";
    }
    if (s.empty()) s = "libgomp's default wait";
    return s;
  }();
  return d.c_str();
}

}  // namespace munsat::runtime
