#pragma once
// An independent reference for the bridge solver, for tests only (header-only, no CVODES).
//
// Different formulation and method from tablegen/: rho(psi) is taken in closed form from the first
// integral, rho = 2F* / (cos psi + sqrt(cos^2 psi + 2 u* F*)) (the positive root of
// u*/2 rho^2 + cos psi rho - F* = 0), so every quantity is a plain integral over psi, evaluated by
// adaptive Gauss-Kronrod (G7/K15) quadrature to ~1e-14 relative; delta2 by plain bisection; the
// liquid-gas integrals are the n(x)n components nn_ax, nn_tr of docs/bridge-math.md (section 3), with mu_Saw =
// A - nn formed afterwards; the fold by golden-section search on d*(delta1), the stable bridge at
// a gap by bisection on [delta1_rupt, delta1_hi]. Slow (tens of microseconds to milliseconds) but simple.
#include <array>
#include <cmath>
#include <functional>
#include <numbers>

namespace munsat::reference {

inline constexpr double kPi = std::numbers::pi;

struct ReferenceBridge {
  double delta1 = 0.0, delta2 = 0.0;  // rad
  double gap = 0.0, volume = 0.0, force = 0.0, energy = 0.0, area = 0.0;
  double nn_ax = 0.0, nn_tr = 0.0;
  std::array<double, 2> mu_Vw{}, mu_Ssw{}, mu_Saw{}, mu_Gamma{};
};

// Adaptive Gauss-Kronrod 15 for N integrands at once; each sub-interval is accepted when the
// K15 - G7 difference is below rel_tol times the K15 value (all integrands here are positive).
template <int N>
class GaussKronrod {
 public:
  using Vec = std::array<double, N>;
  template <class F>
  static Vec integrate(const F& f, double a, double b, double rel_tol = 1e-14, int depth = 0) {
    Vec kronrod{}, gauss{};
    rule(f, a, b, kronrod, gauss);
    bool accept = depth >= 40;
    if (!accept) {
      accept = true;
      for (int k = 0; k < N; ++k)
        if (std::fabs(kronrod[k] - gauss[k]) > rel_tol * std::fabs(kronrod[k]) + 1e-300) accept = false;
    }
    if (accept) return kronrod;
    const double mid = 0.5 * (a + b);
    Vec left = integrate(f, a, mid, rel_tol, depth + 1), right = integrate(f, mid, b, rel_tol, depth + 1);
    for (int k = 0; k < N; ++k) left[k] += right[k];
    return left;
  }

 private:
  template <class F>
  static void rule(const F& f, double a, double b, Vec& kronrod, Vec& gauss) {
    // QUADPACK's 15-point Kronrod nodes/weights and the embedded 7-point Gauss weights.
    static constexpr double x[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                                    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                                    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                                    0.207784955007898467600689403773245, 0.0};
    static constexpr double wk[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                                     0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                                     0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                                     0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
    static constexpr double wg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                                     0.381830050505118944950369775488975, 0.417959183673469387755102040816327};
    const double centre = 0.5 * (a + b), half = 0.5 * (b - a);
    kronrod.fill(0.0);
    gauss.fill(0.0);
    for (int i = 0; i < 8; ++i) {
      const int copies = (i == 7) ? 1 : 2;
      for (int side = 0; side < copies; ++side) {
        const double t = centre + (side == 0 ? 1.0 : -1.0) * half * x[i];
        const Vec v = f(t);
        for (int k = 0; k < N; ++k) {
          kronrod[k] += wk[i] * v[k];
          if (i % 2 == 1) gauss[k] += wg[i / 2] * v[k];
        }
      }
    }
    for (int k = 0; k < N; ++k) {
      kronrod[k] *= half;
      gauss[k] *= half;
    }
  }
};

class ReferenceFamily {
 public:
  ReferenceFamily(double r, double theta_deg, double ustar)
      : r_(r), theta_(theta_deg * kPi / 180.0), u_(ustar) {}

  double force_at(double d1) const {
    const double rho0 = std::sin(d1) / r_;
    return rho0 * std::sin(d1 + theta_) + 0.5 * u_ * rho0 * rho0;
  }
  double delta2_at(double force) const {
    double lo = 0.0, hi = 0.5 * kPi - 0.5 * theta_;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double lhs = std::sin(mid) * std::sin(mid + theta_) + 0.5 * u_ * std::sin(mid) * std::sin(mid);
      (lhs < force ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

  ReferenceBridge at_delta1(double d1) const {
    ReferenceBridge b;
    b.delta1 = d1;
    b.force = force_at(d1);
    b.delta2 = delta2_at(b.force);
    const double psi0 = d1 + theta_ - 0.5 * kPi, psi1 = 0.5 * kPi - b.delta2 - theta_;
    const double F = b.force, u = u_;
    auto integrands = [F, u](double psi) {
      const double c = std::cos(psi), s = std::sin(psi);
      const double rho = 2.0 * F / (c + std::sqrt(c * c + 2.0 * u * F));
      const double ds = rho / (c + u * rho);  // ds/dpsi
      return std::array<double, 5>{c * ds, kPi * rho * rho * c * ds, 2.0 * kPi * rho * ds,
                                   2.0 * kPi * rho * s * s * ds, kPi * rho * c * c * ds};
    };
    const auto q = GaussKronrod<5>::integrate(integrands, psi0, psi1);
    const double R1 = 1.0 / r_;
    auto cap = [](double R, double d) {
      return kPi / 3.0 * R * R * R * (1.0 - std::cos(d)) * (1.0 - std::cos(d)) * (2.0 + std::cos(d));
    };
    b.gap = q[0] - R1 * (1.0 - std::cos(d1)) - (1.0 - std::cos(b.delta2));
    b.volume = q[1] - cap(R1, d1) - cap(1.0, b.delta2);
    b.area = q[2];
    b.nn_ax = q[3];
    b.nn_tr = q[4];
    const double wetted = 2.0 * kPi * (R1 * R1 * (1.0 - std::cos(d1)) + (1.0 - std::cos(b.delta2)));
    b.energy = b.area + u_ * b.volume - std::cos(theta_) * wetted;
    b.mu_Vw = {b.volume, b.volume};
    b.mu_Saw = {b.area - b.nn_ax, b.area - b.nn_tr};
    for (auto [R, d] : {std::pair{R1, d1}, std::pair{1.0, b.delta2}}) {
      const double c = std::cos(d);
      b.mu_Ssw[0] += kPi * R * R * R / 3.0 * 2.0 * (1.0 - c * c * c);
      b.mu_Ssw[1] += kPi * R * R * R / 3.0 * (1.0 - c) * (1.0 - c) * (2.0 + c);
      b.mu_Gamma[0] += kPi * R * R * std::sin(2.0 * d) * std::sin(d + theta_);
      b.mu_Gamma[1] -= kPi * R * R * std::sin(d) * std::sin(d) * std::cos(d + theta_);
    }
    return b;
  }
  double gap_at(double d1) const { return at_delta1(d1).gap; }

  // The fold: golden-section maximisation of d*(delta1) after a coarse scan on (0, d1_hi).
  double rupture_delta1(double d1_hi) const {
    constexpr int kScan = 400;
    int best = 1;
    double best_gap = -1e300;
    for (int k = 1; k < kScan; ++k) {
      const double g = gap_at(d1_hi * k / kScan);
      if (g > best_gap) {
        best_gap = g;
        best = k;
      }
    }
    double a = d1_hi * (best - 1) / kScan, b = d1_hi * (best + 1) / kScan;
    const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - golden * (b - a), d = a + golden * (b - a);
    double gc = gap_at(c), gd = gap_at(d);
    for (int it = 0; it < 80; ++it) {
      if (gc > gd) {
        b = d; d = c; gd = gc;
        c = b - golden * (b - a); gc = gap_at(c);
      } else {
        a = c; c = d; gc = gd;
        d = a + golden * (b - a); gd = gap_at(d);
      }
    }
    return 0.5 * (a + b);
  }

  // Stable bridge at a gap: bisection for d*(delta1) = gap on [delta1_rupt, d1_hi] (d* falls there).
  double stable_delta1_at_gap(double gap, double d1_rupt, double d1_hi) const {
    double lo = d1_rupt, hi = d1_hi;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (gap_at(mid) > gap ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

 private:
  double r_, theta_, u_;
};

}  // namespace munsat::reference
