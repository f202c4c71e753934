#pragma once
// Rolling law "none": no rolling resistance; compiled out of the kernel (active = false).
#include <array>

#include "runtime/contact/parameters.hpp"

namespace munsat::runtime {

struct NoRolling {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
  static constexpr std::array<ParamSpec, 0> params{};
  NoRolling() = default;
  explicit NoRolling(const MaterialValues&) {}
  // rolling spring stiffness (N m / rad) for a normal stiffness kn and rolling radius r (critical step)
  static double critical_stiffness(double /*kn*/, double /*r*/) { return 0.0; }
};

}  // namespace munsat::runtime
