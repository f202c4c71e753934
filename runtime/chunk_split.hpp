#pragma once
// Which fixed chunks of spheres a thread handles in the force pass and the integration.
//
// The chunks (kPartChunks index ranges of the spatially sorted spheres) fix the summation order,
// so any assignment of whole chunks to threads gives bitwise the same result; the assignment only
// decides the speed. Two things matter:
//   * balance: a pair (i < j) belongs to i's chunk, so the first chunk also owns the pairs that
//     cross the periodic boundary to the last one (about 1.4x the mean pair count, the last chunk
//     0.6x); an equal count of chunks per thread leaves the first thread ~10 % more work;
//   * locality: a thread should keep the same spheres in both passes and work on spatial
//     neighbours, so its chunks are contiguous in the CYCLIC order (the last chunk is the first
//     one's neighbour through the periodic boundary).
// split_chunks cuts the cycle into contiguous groups of whole chunks, one per thread, choosing
// the start and the cuts that minimise the largest group's weight (pairs per chunk).
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

namespace munsat::runtime {

struct ChunkRange {
  int first = 0;  // first chunk (index into the cycle 0..n_chunks-1)
  int count = 0;  // number of chunks, taken cyclically: first, first + 1, ... (mod n_chunks)
};

// weight[c] >= 0 for c < N; n_threads >= 1; returns thread `thread`'s range (count 0 when there
// are more threads than chunks and this one has none). Deterministic: every thread computes the
// same split from the same weights.
template <int N>
ChunkRange split_chunks(const std::array<std::int64_t, N>& weight, int n_threads, int thread) {
  const int groups = std::clamp(n_threads, 1, N);
  if (thread >= groups) return {0, 0};
  if (groups == 1) return {0, N};
  std::int64_t total = 0;
  for (std::int64_t w : weight) total += w;
  // for a start s, group g ends at the chunk boundary whose cumulative weight is nearest to
  // (g + 1) total / groups, with at least one chunk per group
  auto cuts_for = [&](int s, std::array<int, N + 1>& cut) {
    cut[0] = 0;
    std::int64_t acc = 0;
    int k = 0;
    for (int g = 0; g < groups - 1; ++g) {
      const double target = static_cast<double>(total) * (g + 1) / groups;
      const int k_min = cut[g] + 1, k_max = N - (groups - 1 - g);  // leave a chunk for each later group
      while (k < k_min) acc += weight[(s + k++) % N];
      while (k < k_max && std::abs(static_cast<double>(acc + weight[(s + k) % N]) - target) <
                              std::abs(static_cast<double>(acc) - target))
        acc += weight[(s + k++) % N];
      cut[g + 1] = k;
    }
    cut[groups] = N;
    std::int64_t worst = 0;
    for (int g = 0; g < groups; ++g) {
      std::int64_t w = 0;
      for (int c = cut[g]; c < cut[g + 1]; ++c) w += weight[(s + c) % N];
      worst = std::max(worst, w);
    }
    return worst;
  };
  int best_s = 0;
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
  std::array<int, N + 1> cut{}, best_cut{};
  for (int s = 0; s < N; ++s) {
    const std::int64_t w = cuts_for(s, cut);
    if (w < best) { best = w; best_s = s; best_cut = cut; }
  }
  return {(best_s + best_cut[thread]) % N, best_cut[thread + 1] - best_cut[thread]};
}

}  // namespace munsat::runtime
