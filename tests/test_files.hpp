#pragma once
// Small file helpers shared by the tests.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace munsat::testing {

// The whole file, byte for byte ("" if it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace munsat::testing
