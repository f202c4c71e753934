#pragma once
// Bracketed one-dimensional root finders used by the bridge solver and family: Brent's method
// (inverse quadratic interpolation / secant / bisection) and a Newton iteration safeguarded by a
// bracket. Both keep a sign change at every step, so they cannot jump off a fold.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace munsat::tablegen::roots {

// Brent's method for f(x) = 0 on [a, b] with f(a) f(b) <= 0 (fa = f(a), fb = f(b) given).
// Stops when the bracket is below x_tol (absolute) or |f| <= f_tol. Returns the best point.
template <class F>
double brent(F&& f, double a, double b, double fa, double fb, double x_tol, double f_tol = 0.0,
             int max_iterations = 200) {
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  if ((fa > 0.0) == (fb > 0.0)) throw std::domain_error("roots::brent: the interval does not bracket a root");
  double c = a, fc = fa, d = b - a, e = d;
  constexpr double eps = std::numeric_limits<double>::epsilon();
  for (int it = 0; it < max_iterations; ++it) {
    if ((fb > 0.0) == (fc > 0.0)) {  // keep the root between b and c
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::fabs(fc) < std::fabs(fb)) {  // b is the best estimate
      a = b; b = c; c = a;
      fa = fb; fb = fc; fc = fa;
    }
    const double tol = 2.0 * eps * std::fabs(b) + 0.5 * x_tol;
    const double half = 0.5 * (c - b);
    if (std::fabs(half) <= tol || fb == 0.0 || std::fabs(fb) <= f_tol) return b;
    if (std::fabs(e) >= tol && std::fabs(fa) > std::fabs(fb)) {
      double p, q;
      const double s = fb / fa;
      if (a == c) {  // secant
        p = 2.0 * half * s;
        q = 1.0 - s;
      } else {  // inverse quadratic interpolation
        const double qa = fa / fc, r = fb / fc;
        p = s * (2.0 * half * qa * (qa - r) - (b - a) * (r - 1.0));
        q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q; else p = -p;
      if (2.0 * p < std::fmin(3.0 * half * q - std::fabs(tol * q), std::fabs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = half;
        e = d;
      }
    } else {
      d = half;
      e = d;
    }
    a = b;
    fa = fb;
    b += (std::fabs(d) > tol) ? d : (half > 0.0 ? tol : -tol);
    fb = f(b);
  }
  return b;
}

// Newton's method kept inside a bracket [lo, hi] on which f falls from f(lo) > 0 to f(hi) < 0
// (the gap along the stable branch). eval(x) returns a tuple {f(x), f'(x), payload...}; the tuple
// of the accepted point is returned, so the caller keeps what it computed there (the bridge).
// A Newton step leaving the bracket is replaced by bisection. x0 is the first guess.
template <class Eval>
auto newton_in_falling_bracket(Eval&& eval, double lo, double hi, double x0, double x_tol, double f_tol,
                               int max_iterations = 100) {
  double x = (x0 > lo && x0 < hi) ? x0 : 0.5 * (lo + hi);
  auto result = eval(x);
  for (int it = 0; it < max_iterations; ++it) {
    const double fx = std::get<0>(result), dfx = std::get<1>(result);
    if (std::fabs(fx) <= f_tol) break;
    if (fx > 0.0) lo = x; else hi = x;
    double next = (dfx < 0.0) ? x - fx / dfx : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const bool converged = std::fabs(next - x) <= x_tol || hi - lo <= x_tol;
    x = next;
    result = eval(x);
    if (converged) break;
  }
  return result;
}

}  // namespace munsat::tablegen::roots
