#pragma once
// One row of measurements: what the output columns (runtime/output_columns.hpp) are read from and
// what the final summary prints.
#include <cmath>
#include <cstdint>
#include <string>

#include "runtime/engine.hpp"
#include "runtime/wet_coupling.hpp"

namespace munsat::runtime {

struct Measure {
  std::int64_t step = 0;
  double time = 0.0;
  int stage = 0;
  std::string stage_type;
  Vec3 eps = Vec3::Zero();  // stage strains, compression positive (eps1, eps2, eps3)
  double eps_norm = 0.0, eps_v = 0.0;
  Mat3 sigma = Mat3::Zero(), sigma_n = Mat3::Zero(), sigma_t = Mat3::Zero();
  double p = 0.0, q = 0.0, p_n = 0.0, q_n = 0.0, p_t = 0.0, q_t = 0.0;
  double porosity = 0.0, volume = 0.0, z = 0.0, z_mech = 0.0;
  double z_near = 0.0;  // 2 near pairs / spheres (output.near_range; runtime/near_pairs.hpp)
  std::int64_t n_contacts = 0, n_rattlers = 0;
  double unbalanced = 0.0, kinetic = 0.0, dt = 0.0;
  bool wet = false;  // wet scene: the capillary columns are written
  WetMeasure w;
};

// p, q of Eqs. 8-9 with axis 1 = x: S1 = s11, S3 = (s22 + s33)/2.
inline void p_q(const Mat3& s, double& p, double& q) {
  const double s1 = s(0, 0), s3 = 0.5 * (s(1, 1) + s(2, 2));
  p = (s1 + 2.0 * s3) / 3.0;
  q = s1 - s3;
}

// ||eps|| of Eq. 7 with eps3 the mean lateral strain.
inline double eps_norm_of(const Vec3& e) {
  const double e3 = 0.5 * (e[1] + e[2]);
  return std::sqrt(e[0] * e[0] + 2.0 * e3 * e3);
}

}  // namespace munsat::runtime
