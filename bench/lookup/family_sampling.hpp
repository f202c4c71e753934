#pragma once
// Shared by lookup_accuracy and tensor_accuracy: command-line values and the random families
// (theta, u*, r, gap fractions) both tools compare against direct solves. Drawn serially from one
// seed, so a run is reproducible; 10 % of the draws sit on each end of the u* and r ranges.
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/table_data.hpp"

namespace munsat::bench {

inline double arg(int argc, char** argv, const std::string& k, double def) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == k) return std::stod(argv[i + 1]);
  return def;
}
inline std::string sarg(int argc, char** argv, const std::string& k, const std::string& def) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == k) return argv[i + 1];
  return def;
}

struct SampledFamily {
  double theta, ustar, r;
  std::vector<double> u;  // gap fractions in [0, 1) along the stable branch
};

struct FamilySample {
  double tmin, tmax, umin, umax, rmin, rmax;  // the box sampled (theta in deg)
  std::vector<SampledFamily> fams;
};

// --families, --seed and the box (--theta-min/max, --ustar-min/max, --r-min/max; default: the table's range).
inline FamilySample sample_families(int argc, char** argv, const TableData& table, std::size_t gaps) {
  const std::size_t families = std::size_t(arg(argc, argv, "--families", 200));
  const unsigned seed = unsigned(arg(argc, argv, "--seed", 1));
  const double tmin = arg(argc, argv, "--theta-min", table.theta_deg.front());
  const double tmax = arg(argc, argv, "--theta-max", table.theta_deg.back());
  const double umin = arg(argc, argv, "--ustar-min", table.ustar.front());
  const double umax = arg(argc, argv, "--ustar-max", table.ustar.back());
  const double rmin = arg(argc, argv, "--r-min", table.r.front());
  const double rmax = arg(argc, argv, "--r-max", table.r.back());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<SampledFamily> fams(families);
  for (auto& f : fams) {
    f.theta = tmin + (tmax - tmin) * U(rng);
    const double a = U(rng), b = U(rng);
    f.ustar = a < 0.1 ? umin : a < 0.2 ? umax : umin * std::pow(umax / umin, U(rng));
    f.r = b < 0.1 ? rmin : b < 0.2 ? rmax : rmin * std::pow(rmax / rmin, U(rng));
    for (std::size_t k = 0; k < gaps; ++k) f.u.push_back(U(rng));
  }
  return {tmin, tmax, umin, umax, rmin, rmax, std::move(fams)};
}

}  // namespace munsat::bench
