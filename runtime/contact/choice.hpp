#pragma once
// A scene's choice of contact laws (by name, laws.hpp) and the [material] values they read.
#include <string>

#include "runtime/contact/parameters.hpp"

namespace munsat::runtime {

struct ContactChoice {
  std::string normal = "linear";      // material.normal
  std::string tangential = "linear";  // material.tangential
  std::string rolling = "none";       // material.rolling
  MaterialValues values;
};

}  // namespace munsat::runtime
