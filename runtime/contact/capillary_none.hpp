#pragma once
// Capillary law "none" (dry scenes): inactive, compiled out of the kernel (if constexpr).
namespace munsat::runtime {

struct NoCapillary {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
};

}  // namespace munsat::runtime
