#include "common/table_certificate.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace munsat {

namespace cf = certificate;

int certificate::quantity_index(std::string_view name) {
  for (std::size_t q = 0; q < kNumQuantities; ++q)
    if (kQuantityNames[q] == name) return int(q);
  return -1;
}

TableCertificate::PerQuantity TableCertificate::axis_sum() const {
  PerQuantity b{};
  for (std::size_t a = 0; a < cf::kNumAxes; ++a)
    for (std::size_t q = 0; q < cf::kNumQuantities; ++q) b[q] += worst[a][q];
  return b;
}

std::array<std::size_t, cf::kNumAxes> TableCertificate::cell_shape_size(std::size_t n_u, std::size_t n_t,
                                                                        std::size_t n_r) {
  const std::size_t nq = cf::kNumQuantities;
  auto m1 = [](std::size_t n) { return n > 0 ? n - 1 : 0; };
  return {n_u * m1(n_t) * n_r * nq, m1(n_u) * n_t * n_r * nq, n_u * n_t * m1(n_r) * nq, n_u * n_t * n_r * nq};
}

TableCertificate::PerQuantity TableCertificate::bound() const {
  if (grid_shape[0] * grid_shape[1] * grid_shape[2] == 0) return axis_sum();
  return bound_in(grid_shape[0], grid_shape[1], grid_shape[2], 0, grid_shape[0], 0, grid_shape[1], 0, grid_shape[2]);
}

TableCertificate::PerQuantity TableCertificate::bound_in(std::size_t n_u, std::size_t n_t, std::size_t n_r,
                                                          std::size_t iu0, std::size_t nu, std::size_t it0,
                                                          std::size_t nt, std::size_t ir0, std::size_t nr) const {
  const std::size_t nq = cf::kNumQuantities;
  const auto sizes = cell_shape_size(n_u, n_t, n_r);
  for (std::size_t a = 0; a < cf::kNumAxes; ++a)
    if (cells[a].size() != sizes[a]) return axis_sum();  // no cell arrays: the axis sum
  const std::array<std::size_t, 3> n{n_u, n_t, n_r}, i0{iu0, it0, ir0}, ext{nu, nt, nr};
  std::array<std::size_t, 3> boxes{};
  std::array<bool, 3> has_cell{};
  for (std::size_t k = 0; k < 3; ++k) {
    if (ext[k] == 0 || i0[k] + ext[k] > n[k]) return PerQuantity{};
    has_cell[k] = ext[k] > 1;
    boxes[k] = has_cell[k] ? ext[k] - 1 : 1;
  }
  // Offset of an entry of axis a's cell array (its own index a cell, the others nodes).
  auto entry = [&](std::size_t a, std::size_t iu, std::size_t it, std::size_t ir) {
    const std::size_t ct = n_t - (a == cf::kTheta ? 1 : 0), cr = n_r - (a == cf::kRatio ? 1 : 0);
    return ((iu * ct + it) * cr + ir) * nq;
  };
  constexpr std::array<std::size_t, 3> axis_of{cf::kUstar, cf::kTheta, cf::kRatio};  // index k: u*, theta, r
  PerQuantity b{};
  for (std::size_t bu = 0; bu < boxes[0]; ++bu)
    for (std::size_t bt = 0; bt < boxes[1]; ++bt)
      for (std::size_t br = 0; br < boxes[2]; ++br) {
        // The box's first and last corner node per axis (one node where the node box has one).
        const std::array<std::size_t, 3> lo{i0[0] + bu, i0[1] + bt, i0[2] + br};
        std::array<std::size_t, 3> hi{};
        for (std::size_t k = 0; k < 3; ++k) hi[k] = lo[k] + (has_cell[k] ? 1 : 0);
        PerQuantity sum{};
        for (std::size_t k = 0; k < 4; ++k) {  // u*, theta, r cells; then the gap axis (k = 3)
          if (k < 3 && !has_cell[k]) continue;
          const std::size_t a = k < 3 ? axis_of[k] : std::size_t(cf::kGapAxis);
          PerQuantity w{};
          for (std::size_t iu = lo[0]; iu <= (k == 0 ? lo[0] : hi[0]); ++iu)
            for (std::size_t it = lo[1]; it <= (k == 1 ? lo[1] : hi[1]); ++it)
              for (std::size_t ir = lo[2]; ir <= (k == 2 ? lo[2] : hi[2]); ++ir) {
                const double* c = &cells[a][entry(a, iu, it, ir)];
                for (std::size_t q = 0; q < nq; ++q) w[q] = std::max(w[q], c[q]);
              }
          for (std::size_t q = 0; q < nq; ++q) sum[q] += w[q];
        }
        for (std::size_t q = 0; q < nq; ++q) b[q] = std::max(b[q], sum[q]);
      }
  return b;
}

std::string certificate_text(const TableCertificate::PerQuantity& e) {
  double tensors = 0.0;
  for (std::size_t q = cf::kSswAx; q < cf::kNumQuantities; ++q) tensors = std::max(tensors, e[q]);
  return fmt::format("F* {:.2e}, V* {:.2e}, d_rupt {:.2e}, tensors {:.2e}", e[cf::kForce], e[cf::kVolume],
                     e[cf::kRupture], tensors);
}

}  // namespace munsat
