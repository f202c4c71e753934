// munsat._core.solve_one / solve_many / rupture_one / rupture_many: the bridges of
// `munsat-tablegen solve|rupture` (tablegen/requests.hpp), one at a time or for arrays.
//
// Arrays: elements with the same (r, theta, u*) share a family (its construction is most of the
// cost); a family is not thread-safe, so large groups are cut into chunks with a family each,
// and the chunks run in parallel (OpenMP, without the GIL). A shared family gives every bridge
// bitwise what a fresh one gives (its lazily re-spaced branch samples do not depend on the
// order of the requests), so each element equals the command line's answer for it.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <tuple>

#include "common/input_error.hpp"
#include "python/src/bindings.hpp"
#include "tablegen/requests.hpp"

namespace munsat::python {

namespace {

using tablegen::BridgeFamily;
using tablegen::SolverAccuracy;

struct Task {
  std::size_t first, count;  // into the sorted index list
};

// The valid elements sorted by (r, theta, u*) and cut into tasks of at most `chunk` elements
// that share one (r, theta, u*); invalid ones are reported to `invalid`.
template <class Invalid>
std::vector<Task> group(const FlatInput& r, const FlatInput& theta, const FlatInput& ustar, std::size_t n,
                        std::size_t min_chunk, int threads, std::vector<std::size_t>& order, Invalid&& invalid) {
  order.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (!invalid(i)) order.push_back(i);
  auto key = [&](std::size_t i) { return std::make_tuple(r[i], theta[i], ustar[i]); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<Task> tasks;
  for (std::size_t a = 0; a < order.size();) {
    std::size_t b = a + 1;
    while (b < order.size() && key(order[b]) == key(order[a])) ++b;
    const std::size_t size = b - a;
    const std::size_t chunk = std::max(min_chunk, (size + 4 * std::size_t(threads) - 1) / (4 * std::size_t(threads)));
    for (std::size_t c = a; c < b; c += chunk) tasks.push_back({c, std::min(chunk, b - c)});
    a = b;
  }
  return tasks;
}

py::dict solve_one(double r, double theta, double ustar, std::optional<double> gap, std::optional<double> delta1,
                   double rel_tol) {
  tablegen::check_gap_or_delta1(gap.has_value(), delta1.has_value());
  const auto p = tablegen::validated_parameters(r, theta, ustar, rel_tol);
  if (gap) tablegen::validate_gap(*gap);
  if (delta1) tablegen::validate_delta1(*delta1);
  BridgeProperties b;
  {
    py::gil_scoped_release release;
    const BridgeFamily family(p, SolverAccuracy{rel_tol});
    b = gap ? tablegen::stable_bridge(family, *gap) : tablegen::bridge_at_delta1(family, *delta1);
    tablegen::check_finite(b);
  }
  return bridge_dict(b);
}

py::dict rupture_one(double r, double theta, double ustar, double rel_tol) {
  const auto p = tablegen::validated_parameters(r, theta, ustar, rel_tol);
  BridgeProperties b;
  {
    py::gil_scoped_release release;
    b = tablegen::rupture_bridge(BridgeFamily(p, SolverAccuracy{rel_tol}));
    tablegen::check_finite(b);
  }
  return bridge_dict(b);
}

// x: gaps (by_delta1 false) or filling angles in degrees; nan_on_error: InputError -> NaN row.
py::dict solve_many(const FlatInput& r, const FlatInput& theta, const FlatInput& ustar, const FlatInput* x,
                    bool by_delta1, double rel_tol, bool nan_on_error, int threads_requested) {
  const bool rupture = x == nullptr;
  std::vector<const FlatInput*> inputs{&r, &theta, &ustar};
  if (x) inputs.push_back(x);
  const std::size_t n = element_count(inputs);
  const int threads = thread_count(threads_requested);
  PropertyColumns out(n, {});
  FirstError first_error;
  {
    py::gil_scoped_release release;
    auto fail = [&](std::size_t i, const std::exception_ptr& e) {
      if (first_error.record_or_nan(i, e, nan_on_error)) out.store_nan(i);
    };
    auto invalid = [&](std::size_t i) {
      try {
        tablegen::validated_parameters(r[i], theta[i], ustar[i], rel_tol);
        if (x && !by_delta1) tablegen::validate_gap((*x)[i]);
        if (x && by_delta1) tablegen::validate_delta1((*x)[i]);
        return false;
      } catch (...) {
        fail(i, std::current_exception());
        return true;
      }
    };
    std::vector<std::size_t> order;
    // a rupture needs one family per (r, theta, u*); a solve reuses it for a chunk of elements
    const std::size_t min_chunk = rupture ? std::numeric_limits<std::size_t>::max() / 2 : 32;
    const std::vector<Task> tasks = group(r, theta, ustar, n, min_chunk, threads, order, invalid);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      const Task& task = tasks[t];
      const std::size_t i0 = order[task.first];
      std::optional<BridgeFamily> family;
      try {
        family.emplace(tablegen::BridgeParameters{r[i0], theta[i0], ustar[i0]}, SolverAccuracy{rel_tol});
      } catch (...) {
        for (std::size_t k = 0; k < task.count; ++k) fail(order[task.first + k], std::current_exception());
        continue;
      }
      if (rupture) {
        try {
          const BridgeProperties b = tablegen::rupture_bridge(*family);
          tablegen::check_finite(b);
          for (std::size_t k = 0; k < task.count; ++k) out.store(order[task.first + k], b);
        } catch (...) {
          for (std::size_t k = 0; k < task.count; ++k) fail(order[task.first + k], std::current_exception());
        }
        continue;
      }
      for (std::size_t k = 0; k < task.count; ++k) {
        const std::size_t i = order[task.first + k];
        try {
          const BridgeProperties b = by_delta1 ? tablegen::bridge_at_delta1(*family, (*x)[i])
                                               : tablegen::stable_bridge(*family, (*x)[i]);
          tablegen::check_finite(b);
          out.store(i, b);
        } catch (...) {
          fail(i, std::current_exception());
        }
      }
    }
  }
  first_error.rethrow();
  return out.to_dict();
}

}  // namespace

void register_bridges(py::module_& m) {
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  m.attr("DEFAULT_REL_TOL") = SolverAccuracy{}.rel_tol;
  m.def("check_gap_or_delta1", &tablegen::check_gap_or_delta1, py::arg("has_gap"), py::arg("has_delta1"));
  m.def("solve_one", &solve_one, py::arg("r"), py::arg("theta_deg"), py::arg("ustar"), py::arg("gap"),
        py::arg("delta1_deg"), py::arg("rel_tol"));
  m.def("rupture_one", &rupture_one, py::arg("r"), py::arg("theta_deg"), py::arg("ustar"), py::arg("rel_tol"));
  m.def(
      "solve_many",
      [](const Array& r, const Array& theta, const Array& ustar, const Array& x, bool by_delta1, double rel_tol,
         bool nan_on_error, int threads) {
        const FlatInput fr(r), ft(theta), fu(ustar), fx(x);
        return solve_many(fr, ft, fu, &fx, by_delta1, rel_tol, nan_on_error, threads);
      },
      py::arg("r"), py::arg("theta_deg"), py::arg("ustar"), py::arg("x"), py::arg("by_delta1"), py::arg("rel_tol"),
      py::arg("nan_on_error"), py::arg("threads"));
  m.def(
      "rupture_many",
      [](const Array& r, const Array& theta, const Array& ustar, double rel_tol, bool nan_on_error, int threads) {
        const FlatInput fr(r), ft(theta), fu(ustar);
        return solve_many(fr, ft, fu, nullptr, false, rel_tol, nan_on_error, threads);
      },
      py::arg("r"), py::arg("theta_deg"), py::arg("ustar"), py::arg("rel_tol"), py::arg("nan_on_error"),
      py::arg("threads"));
}

}  // namespace munsat::python
