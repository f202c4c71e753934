#include "common/memory_guard.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "common/input_error.hpp"

namespace munsat {
namespace {

std::optional<double> read_number(const std::string& path) {
  std::ifstream in(path);
  std::string s;
  if (!(in >> s) || s == "max") return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str()) return std::nullopt;
  return v;
}

std::optional<double> mem_available() {
  std::ifstream in("/proc/meminfo");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    double kb = 0.0;
    if (ls >> key >> kb && key == "MemAvailable:") return kb * 1024.0;
  }
  return std::nullopt;
}

std::string gigabytes(double b) { return fmt::format("{:.3g} GB", b / 1e9); }

}  // namespace

std::optional<double> available_memory_bytes() {
  std::optional<double> avail = mem_available();
  const auto limit = read_number("/sys/fs/cgroup/memory.max");
  const auto used = read_number("/sys/fs/cgroup/memory.current");
  if (limit && used) avail = std::min(avail.value_or(*limit - *used), *limit - *used);
  if (const char* env = std::getenv("MUNSAT_MEMORY_LIMIT_BYTES")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end != env && v >= 0.0) avail = std::min(avail.value_or(v), v);
  }
  return avail;
}

void check_memory(const std::string& key, const std::string& value, double bytes_needed, const std::string& what) {
  const auto avail = available_memory_bytes();
  if (!avail || bytes_needed <= *avail) return;
  throw InputError(key, value,
                   fmt::format("{} needs about {} of memory, and {} are available on this machine: reduce it",
                               what, gigabytes(bytes_needed), gigabytes(*avail)));
}

}  // namespace munsat
