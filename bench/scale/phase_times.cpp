// Where a step's time goes on a large packing: the dry benchmark shear (bench/dem/shear.toml: linear
// law, k_s = 0.25 k_n, 30 deg, damping 0.2, R = 1 at 20 1/s) of a packing file, with the list
// builds, the force passes and the integration timed apart (wall clock, after 20 warm-up steps).
// Usage: phase_times PACKING STEPS   (threads: OMP_NUM_THREADS)
// Prints one line: spheres, contacts, list pairs, builds, ns per contact-step of each phase and in
// all, the peak resident memory per sphere.
#include <omp.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "runtime/engine.hpp"

using munsat::runtime::Engine;
using munsat::runtime::Mat3;
using munsat::runtime::Vec3;

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

long peak_rss_kb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: phase_times PACKING STEPS\n");
    return 2;
  }
  const int steps = std::stoi(argv[2]);
  Engine e;
  munsat::runtime::EngineParams ep;  // the defaults are the benchmark's material
  e.set_params(ep);
  std::ifstream in(argv[1]);
  std::string line;
  bool cell = false;
  std::int64_t id = 0;
  std::vector<std::array<double, 4>> xs;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    if (!cell) {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) is >> e.H(a, b);
      cell = true;
      continue;
    }
    std::array<double, 4> x{};
    is >> x[0] >> x[1] >> x[2] >> x[3];
    xs.push_back(x);
  }
  e.edit_particles().resize(xs.size());
  const Mat3 Hi = e.H.inverse();
  for (const auto& x : xs) {
    const std::size_t k = static_cast<std::size_t>(id);
    const Vec3 s = Hi * Vec3(x[0], x[1], x[2]);
    for (int d = 0; d < 3; ++d) e.edit_particles().s[d][k] = s[d];
    e.edit_particles().q[0][k] = 1.0;
    e.edit_particles().r[k] = x[3];
    e.edit_particles().m[k] = 4.0 / 3.0 * 3.14159265358979323846 * x[3] * x[3] * x[3] * ep.density;
    e.edit_particles().inv_m[k] = 1.0 / e.particles().m[k];
    e.edit_particles().inv_I[k] = 1.0 / (0.4 * e.particles().m[k] * x[3] * x[3]);
    e.edit_particles().id[k] = id++;
  }
  e.update_dt();
  const double rate = 20.0;
  e.L = Vec3(-rate, 0.5 * rate, 0.5 * rate).asDiagonal();
  e.want_sums = false;
  double t_build = 0, t_force = 0, t_integ = 0;
  std::int64_t builds = 0, contact_steps = 0;
  for (int s = 0; s < steps + 20; ++s) {
    const bool timed = s >= 20;
    double t0 = now();
    if (e.list_invalid()) {
      e.build_list();
      if (timed) { t_build += now() - t0; ++builds; }
    }
    t0 = now();
    e.compute_forces();
    const double t1 = now();
    e.integrate();
    const double t2 = now();
    if (timed) {
      t_force += t1 - t0;
      t_integ += t2 - t1;
      std::int64_t c = 0;
      for (std::uint8_t t : e.pairs.touching) c += t;
      contact_steps += c;
    }
  }
  const double cs = static_cast<double>(contact_steps);
  std::int64_t c = 0;
  for (std::uint8_t t : e.pairs.touching) c += t;
  std::printf("spheres %zu contacts %lld pairs %zu threads %d builds %lld ns/contact-step: build %.2f force %.2f "
              "integrate %.2f total %.2f peak_rss_per_sphere %.0f B\n",
              e.size(), static_cast<long long>(c), e.pairs.size(), omp_get_max_threads(),
              static_cast<long long>(builds), 1e9 * t_build / cs, 1e9 * t_force / cs, 1e9 * t_integ / cs,
              1e9 * (t_build + t_force + t_integ) / cs, 1024.0 * static_cast<double>(peak_rss_kb()) / static_cast<double>(e.size()));
  return 0;
}
