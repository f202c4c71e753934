#pragma once
#include <bit>
#include <cstdint>

// The per-contact functions of the sub-models are inlined into the kernel's SIMD loop (a call
// there would keep the loop scalar).
#define MUNSAT_ALWAYS_INLINE inline __attribute__((always_inline))

namespace munsat::runtime {

// c ? a : b as a bit blend: the compiler keeps both operands evaluated (no branch it could sink
// them into), so loops over contacts stay branch-free and vectorise
MUNSAT_ALWAYS_INLINE double select(bool c, double a, double b) {
  const std::uint64_t m = std::uint64_t{0} - static_cast<std::uint64_t>(c);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & m) | (std::bit_cast<std::uint64_t>(b) & ~m));
}

}  // namespace munsat::runtime
