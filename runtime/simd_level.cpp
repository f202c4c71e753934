#include "runtime/simd_level.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace munsat::runtime {

int simd_level() {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  static const int level = [] {
    __builtin_cpu_init();
    int l = __builtin_cpu_supports("avx2") ? 2
            : (__builtin_cpu_supports("sse4.2") && __builtin_cpu_supports("popcnt")) ? 1
                                                                                     : 0;
    const char* no_avx2 = std::getenv("MUNSAT_NO_AVX2");
    if (no_avx2 && *no_avx2 && *no_avx2 != '0') l = std::min(l, 1);
    if (const char* e = std::getenv("MUNSAT_SIMD")) {
      const std::string v(e);
      const int cap = v == "sse2" ? 0 : v == "sse4.2" ? 1 : v == "avx2" ? 2 : -1;
      if (cap < 0)
        throw std::runtime_error("MUNSAT_SIMD = '" + v + "': allowed sse2, sse4.2, avx2 (caps the SIMD variant)");
      l = std::min(l, cap);
    }
    return l;
  }();
  return level;
#else
  return 0;
#endif
}

}  // namespace munsat::runtime
