#pragma once
// Interpolation building blocks of the table lookup: per-axis stencils (linear, or Lagrange
// through kCrossPoints nodes, on any monotone grid) and cubic Hermite segments in Horner form.
#include <algorithm>
#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <utility>

namespace munsat::interp {

enum class Method { kLinear, kCubic };

Method parse_method(const std::string& name);  // "linear" | "cubic"; InputError otherwise
const char* method_name(Method m);

// Index i of the grid interval [a[i], a[i+1]] that holds x (a increasing, n >= 2),
// clamped to [0, n-2]; 0 for n == 1.
inline std::size_t find_interval(std::span<const double> a, double x) {
  if (a.size() < 2) return 0;
  auto it = std::upper_bound(a.begin(), a.end(), x);
  std::size_t i = it == a.begin() ? 0 : static_cast<std::size_t>(it - a.begin()) - 1;
  return std::min(i, a.size() - 2);
}

// Number of nodes per axis of the "cubic" scheme across theta, u*, r: a 6-point (quintic)
// Lagrange stencil. These axes are interpolated only when a slice or a pair curve is built,
// never in the hot loop, so the higher order costs nothing per time step.
inline constexpr std::size_t kCrossPoints = 6;

// Weights of the nodes first..first+count-1 (count <= kCrossPoints) that interpolate at x.
struct Stencil {
  std::size_t first = 0;
  std::size_t count = 1;
  std::array<double, kCrossPoints> w{1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
};

// Nodes used for grid interval i of an n-node axis: kLinear its two ends; kCubic kCrossPoints
// nodes centred on the interval (shifted inwards at the ends; fewer when the axis is shorter).
inline std::pair<std::size_t, std::size_t> interval_nodes(std::size_t i, std::size_t n, Method m) {
  if (n <= 1) return {0, 1};
  const std::size_t pts = m == Method::kLinear ? 2 : std::min(kCrossPoints, n);
  const long first = std::clamp(long(i) - long(pts / 2 - 1), 0L, long(n - pts));
  return {std::size_t(first), pts};
}

// coord: the grid in the interpolation coordinate (e.g. log u*), increasing. Lagrange weights
// of the interval_nodes() around x. A node hit exactly gives a one-node stencil.
inline Stencil make_stencil(std::span<const double> coord, double x, Method m) {
  Stencil st;
  const std::size_t n = coord.size();
  if (n <= 1) return st;
  for (std::size_t k = 0; k < n; ++k)
    if (coord[k] == x) {
      st.first = k;
      return st;
    }
  const auto [first, want] = interval_nodes(find_interval(coord, x), n, m);
  st.first = first;
  st.count = want;
  for (std::size_t a = 0; a < want; ++a) {
    double w = 1.0;
    for (std::size_t b = 0; b < want; ++b)
      if (b != a) w *= (x - coord[first + b]) / (coord[first + a] - coord[first + b]);
    st.w[a] = w;
  }
  return st;
}

// Cubic on t in [0, 1] from values f0, f1 and derivatives m0, m1 with respect to t.
struct Cubic {
  double c0 = 0, c1 = 0, c2 = 0, c3 = 0;
  double operator()(double t) const { return c0 + t * (c1 + t * (c2 + t * c3)); }
};
inline Cubic hermite(double f0, double f1, double m0, double m1) {
  return {f0, m0, 3.0 * (f1 - f0) - 2.0 * m0 - m1, 2.0 * (f0 - f1) + m0 + m1};
}
inline Cubic linear_segment(double f0, double f1) { return {f0, f1 - f0, 0.0, 0.0}; }

}  // namespace munsat::interp
