// Oblique impacts of two equal spheres with the Hertz-Mindlin law (no damping): sphere 1 at
// x = -(2 r + gap0) moving with (v_n, v_t, 0) towards sphere 2 at rest at the origin. Prints, per
// tangential speed, the velocities and spins of both spheres after the contact ended (CSV).
// usage: two_sphere_impact RADIUS_M DENSITY YOUNG_PA POISSON FRICTION_COEF V_N DT V_T [V_T ...]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "runtime/engine.hpp"

using namespace munsat::runtime;

int main(int argc, char** argv) {
  if (argc < 9) {
    std::fprintf(stderr, "usage: %s RADIUS_M DENSITY YOUNG_PA POISSON FRICTION_COEF V_N DT V_T [V_T ...]\n", argv[0]);
    return 2;
  }
  const double r = std::atof(argv[1]), rho = std::atof(argv[2]), young = std::atof(argv[3]),
               nu = std::atof(argv[4]), mu = std::atof(argv[5]), vn = std::atof(argv[6]), dt = std::atof(argv[7]);
  const double cell = 40.0 * r, gap0 = 1e-3 * r;
  std::printf("v_t,v1x,v1y,v1z,w1x,w1y,w1z,v2x,v2y,v2z,w2x,w2y,w2z,steps\n");
  for (int a = 8; a < argc; ++a) {
    const double vt = std::atof(argv[a]);
    EngineParams ep;
    ep.density = rho;
    ep.young = young;
    ep.damping = 0.0;
    ep.dt_fixed = dt;
    ep.tan_phi = mu;
    ep.contact.normal = "hertz";
    ep.contact.tangential = "mindlin";
    ep.contact.values.set("poisson", nu);
    Engine e;
    e.set_params(ep);
    e.H = Mat3::Identity() * cell;
    const Vec3 c(0.5 * cell, 0.5 * cell, 0.5 * cell);
    e.edit_particles().add((c - Vec3(2.0 * r + gap0, 0.0, 0.0)) / cell, r, rho, 0);
    e.edit_particles().add(c / cell, r, rho, 1);
    e.update_dt();
    e.edit_particles().v[0][0] = vn;
    e.edit_particles().v[1][0] = vt;
    bool was = false;
    long steps = 0;
    for (; steps < 100000000; ++steps) {
      e.advance();
      const bool now = e.sums.n_contacts > 0;
      if (was && !now) break;
      was = now;
    }
    std::vector<double> row;
    for (std::int64_t id : {0, 1}) {
      std::size_t k = 0;
      while (e.particles().id[k] != id) ++k;
      for (int d = 0; d < 3; ++d) row.push_back(e.particles().v[d][k]);
      for (int d = 0; d < 3; ++d) row.push_back(e.particles().w[d][k]);
    }
    std::printf("%.9g", vt);
    for (double x : row) std::printf(",%.12g", x);
    std::printf(",%ld\n", steps);
  }
  return 0;
}
