// bench_lookup: ns per evaluation of F* (and F*, V* together) in a DEM-shaped loop: many wet
// pairs, each with its fixed r and u* (its PairBridge built once), the gaps varying per step.
// Radii are drawn from a continuous distribution, so every pair has its own curve (the worst
// case for memory: ~1.5 KB per pair); 1000 pairs fit in cache, 100000 do not.
//   bench_lookup --table FILE.h5 [google-benchmark flags]   (default table: out/water_glass.h5)
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "common/table_lookup.hpp"
#include "common/table_reader.hpp"

using namespace munsat;

namespace {

std::string g_table = "out/water_glass.h5";

struct Scene {
  std::vector<PairBridge> pairs;
  std::vector<double> gap0;  // metres
  double amplitude = 0;
};

Scene make_scene(interp::Method m, std::size_t n_pairs) {
  // Glass beads of radius 50..500 um in water at u_c = 10 kPa: u* = u_c R2/gamma spans ~7..70, r 1..10.
  SceneLookup::Scene sc;
  sc.surface_tension = 0.073;
  sc.theta_deg = 17.3;  // between table nodes: the slice interpolates in theta
  sc.capillary_pressure = 1.0e4;  // Pa
  sc.radius_min = 50e-6;
  sc.radius_max = 500e-6;
  sc.method = m;
  static std::vector<std::shared_ptr<SceneLookup>> keep;
  auto lookup = std::make_shared<SceneLookup>(g_table, sc);
  keep.push_back(lookup);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  Scene s;
  for (std::size_t i = 0; i < n_pairs; ++i) {
    const double ra = sc.radius_min * std::pow(sc.radius_max / sc.radius_min, U(rng));
    const double rb = sc.radius_min * std::pow(sc.radius_max / sc.radius_min, U(rng));
    s.pairs.push_back(lookup->pair(ra, rb));
    s.gap0.push_back(s.pairs.back().rupture_gap_m() * 0.8 * U(rng));
  }
  return s;
}

void BM_force(benchmark::State& state, interp::Method m) {
  const Scene s = make_scene(m, std::size_t(state.range(0)));
  const std::size_t n = s.pairs.size();
  std::vector<double> gap = s.gap0;
  std::size_t step = 0;
  for (auto _ : state) {
    const double f = 1.0 + 1e-3 * double(step++ & 15);  // gaps drift from step to step
    double acc = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const PairBridge& p = s.pairs[i];
      const double g = gap[i] * f;
      if (!p.ruptured(g)) acc += p.force_newton(g);
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
  state.counters["ns_per_eval"] = benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_force_volume(benchmark::State& state, interp::Method m) {
  const Scene s = make_scene(m, std::size_t(state.range(0)));
  const std::size_t n = s.pairs.size();
  std::size_t step = 0;
  for (auto _ : state) {
    const double f = 1.0 + 1e-3 * double(step++ & 15);
    double acc = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const PairBridge& p = s.pairs[i];
      const double g = s.gap0[i] * f;
      if (!p.ruptured(g)) {
        double fn, v;
        p.force_volume(g, fn, v);
        acc += fn + v;
      }
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
  state.counters["ns_per_eval"] = benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--table" && i + 1 < argc) {
      g_table = argv[++i];
      continue;
    }
    rest.push_back(argv[i]);
  }
  int n = int(rest.size());
  for (auto m : {interp::Method::kLinear, interp::Method::kCubic}) {
    const std::string name = interp::method_name(m);
    benchmark::RegisterBenchmark(("force/" + name).c_str(), BM_force, m)->Arg(1000)->Arg(10000)->Arg(100000);
    benchmark::RegisterBenchmark(("force_volume/" + name).c_str(), BM_force_volume, m)->Arg(1000)->Arg(10000)->Arg(100000);
  }
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
