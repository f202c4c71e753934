// The thread split of the fixed chunks (runtime/chunk_split.hpp): every chunk exactly once, each
// thread a contiguous run in the cyclic order, and balance within one chunk's weight of the ideal.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "runtime/chunk_split.hpp"

using munsat::runtime::ChunkRange;
using munsat::runtime::split_chunks;

namespace {

constexpr int N = 16;

// checks the partition and returns the largest group weight
std::int64_t check_partition(const std::array<std::int64_t, N>& w, int threads) {
  std::vector<int> owner(N, -1);
  std::int64_t worst = 0;
  int used = 0;
  for (int t = 0; t < threads; ++t) {
    const ChunkRange r = split_chunks<N>(w, threads, t);
    EXPECT_GE(r.first, 0);
    EXPECT_LT(r.first, N);
    EXPECT_GE(r.count, 0);
    if (t < std::min(threads, N)) {
      EXPECT_GE(r.count, 1) << "thread " << t << " of " << threads << " idle";
    }
    std::int64_t g = 0;
    for (int q = 0; q < r.count; ++q) {
      const int c = (r.first + q) % N;
      EXPECT_EQ(owner[c], -1) << "chunk " << c << " given twice (threads " << threads << ")";
      owner[c] = t;
      g += w[c];
    }
    used += r.count;
    worst = std::max(worst, g);
  }
  EXPECT_EQ(used, N);
  for (int c = 0; c < N; ++c) EXPECT_GE(owner[c], 0) << "chunk " << c << " not given (threads " << threads << ")";
  return worst;
}

}  // namespace

TEST(ChunkSplit, EveryChunkOnceContiguousAndBalanced) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, 5000);
  for (int trial = 0; trial < 50; ++trial) {
    std::array<std::int64_t, N> w;
    for (auto& x : w) x = pick(rng);
    const std::int64_t total = std::accumulate(w.begin(), w.end(), std::int64_t{0});
    const std::int64_t wmax = *std::max_element(w.begin(), w.end());
    for (int threads = 1; threads <= 20; ++threads) {
      const std::int64_t worst = check_partition(w, threads);
      // contiguous groups of whole chunks: within one chunk of the ideal share
      const int groups = std::min(threads, N);
      EXPECT_LE(static_cast<double>(worst), static_cast<double>(total) / groups + static_cast<double>(wmax))
          << "trial " << trial << ", threads " << threads;
    }
  }
}

TEST(ChunkSplit, PeriodicPairOwnershipIsBalancedOverTwoThreads) {
  // the pair counts of the benchmark packing (10,000 spheres, bench/dem): the first chunk owns the
  // pairs across the periodic boundary, the last owns fewest. Equal halves (0-7 / 8-15) give the
  // first thread 52.6 % of the pairs; the cyclic split must do better than 50.5 %.
  const std::array<std::int64_t, N> w = {3970, 2785, 2810, 2783, 2818, 2736, 2806, 2772,
                                        2797, 2820, 2793, 2823, 2765, 2794, 2767, 1637};
  const std::int64_t total = std::accumulate(w.begin(), w.end(), std::int64_t{0});
  std::int64_t halves = 0;
  for (int c = 0; c < 8; ++c) halves += w[c];
  EXPECT_GT(static_cast<double>(halves) / total, 0.52);
  const std::int64_t worst = check_partition(w, 2);
  EXPECT_LT(static_cast<double>(worst) / total, 0.505);
  // and both threads keep eight chunks (the integration's share of spheres is equal too)
  EXPECT_EQ(split_chunks<N>(w, 2, 0).count, 8);
  EXPECT_EQ(split_chunks<N>(w, 2, 1).count, 8);
}

TEST(ChunkSplit, OneThreadTakesAllInOrder) {
  std::array<std::int64_t, N> w;
  w.fill(7);
  const ChunkRange r = split_chunks<N>(w, 1, 0);
  EXPECT_EQ(r.first, 0);
  EXPECT_EQ(r.count, N);
  // all weights zero (no pairs yet) still gives a valid partition
  w.fill(0);
  for (int threads = 1; threads <= 20; ++threads) check_partition(w, threads);
}
