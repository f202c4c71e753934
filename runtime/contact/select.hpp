#pragma once
#include <bit>
#include <cstdint>

namespace munsat::runtime {

// c ? a : b as a bit blend: the compiler keeps both operands evaluated (no branch it could sink
// them into), so loops over contacts stay branch-free and vectorise
inline double select(bool c, double a, double b) {
  const std::uint64_t m = std::uint64_t{0} - static_cast<std::uint64_t>(c);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & m) | (std::bit_cast<std::uint64_t>(b) & ~m));
}

}  // namespace munsat::runtime
