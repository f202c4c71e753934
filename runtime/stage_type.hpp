#pragma once
// The stage types of a scene's [[stage]] array and what each one is: its name in scene files, CSV
// rows and messages, and how the runner drives the cell during it (runtime/stages.cpp).
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace munsat::runtime {

enum class StageType { generate, compact, stabilize, wet, strain_path, triaxial };

inline constexpr std::array<StageType, 6> kStageTypes = {StageType::generate, StageType::compact,
                                                         StageType::stabilize, StageType::strain_path,
                                                         StageType::triaxial, StageType::wet};

constexpr std::string_view stage_name(StageType t) {
  switch (t) {
    case StageType::generate: return "generate";
    case StageType::compact: return "compact";
    case StageType::stabilize: return "stabilize";
    case StageType::wet: return "wet";
    case StageType::strain_path: return "strain_path";
    case StageType::triaxial: return "triaxial";
  }
  return "?";
}

inline std::optional<StageType> parse_stage_type(std::string_view name) {
  for (StageType t : kStageTypes)
    if (stage_name(t) == name) return t;
  return std::nullopt;
}

// "generate, compact, ..." (the allowed values in error messages)
inline std::string stage_type_list() {
  std::string s;
  for (StageType t : kStageTypes) s += (s.empty() ? "" : ", ") + std::string(stage_name(t));
  return s;
}

// The servo holds every axis at a target mean stress (the total stress Sigma when wet) until the
// packing is in equilibrium: compact, stabilize, wet.
constexpr bool holds_isotropic_stress(StageType t) {
  return t == StageType::compact || t == StageType::stabilize || t == StageType::wet;
}
// A servo acts on some axis (the stress sums are needed at every step).
constexpr bool is_servo(StageType t) { return holds_isotropic_stress(t) || t == StageType::triaxial; }

}  // namespace munsat::runtime
