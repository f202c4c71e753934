#pragma once
// Which SIMD variant of the contact-law block and the integrator tile runs: 0 the x86-64 baseline
// (SSE2), 1 SSE4.2, 2 AVX2 -- the best the CPU has, capped by MUNSAT_SIMD=sse2|sse4.2|avx2
// (MUNSAT_NO_AVX2=1, the older switch, caps at SSE4.2). Every variant runs the same IEEE
// operations (never FMA), so the results are bitwise the same. Throws std::runtime_error on a bad
// MUNSAT_SIMD; evaluated once.
namespace munsat::runtime {

int simd_level();

}  // namespace munsat::runtime
