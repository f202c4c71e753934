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

TableCertificate::PerQuantity TableCertificate::bound() const {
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

TableCertificate::PerQuantity TableCertificate::bound_in(std::size_t n_u, std::size_t n_t, std::size_t n_r,
                                                          std::size_t iu0, std::size_t nu, std::size_t it0,
                                                          std::size_t nt, std::size_t ir0, std::size_t nr) const {
  PerQuantity b{};
  const std::size_t nq = cf::kNumQuantities;
  // Cells of axis a inside the box: for the axis under test the cells between two box nodes.
  for (std::size_t a = 0; a < cf::kNumAxes; ++a) {
    const std::size_t du = a == cf::kUstar ? 1 : 0, dt = a == cf::kTheta ? 1 : 0, dr = a == cf::kRatio ? 1 : 0;
    const std::size_t cu = n_u - du, ct = n_t - dt, cr = n_r - dr;  // cell counts of this axis' array
    const std::size_t eu = nu > du ? nu - du : 0, et = nt > dt ? nt - dt : 0, er = nr > dr ? nr - dr : 0;
    const auto& c = cells[a];
    if (c.size() != cu * ct * cr * nq) continue;
    PerQuantity w{};
    for (std::size_t iu = iu0; iu < iu0 + eu; ++iu)
      for (std::size_t it = it0; it < it0 + et; ++it)
        for (std::size_t ir = ir0; ir < ir0 + er; ++ir)
          for (std::size_t q = 0; q < nq; ++q) w[q] = std::max(w[q], c[((iu * ct + it) * cr + ir) * nq + q]);
    for (std::size_t q = 0; q < nq; ++q) b[q] += w[q];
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
