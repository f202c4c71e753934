#pragma once
// CVODES integration of one Laplace-Young meridian with the tangent angle psi as the
// independent variable (docs/bridge-math.md, section 2):
//     ds/dpsi = rho / (cos psi + u* rho),  dz/dpsi = cos psi ds/dpsi,
// valid for u* >= 0 and psi in (-90, 90) deg, where d psi/ds > 0. rho is an explicit function of psi
// through the first integral F* = rho cos psi + u*/2 rho^2 (rho = 2F*/(cos psi + sqrt(cos^2 psi +
// 2u* F*)), no cancellation), so the one CVODES state is z; quadratures (CVodeQuadInit,
// error-controlled): the volume and area integrals, the two components of the liquid-gas tensor
// mu_Saw, and two F-derivatives used for d(gap)/d(delta1) and d(V)/d(delta1). Adams-Moulton with
// fixed-point iteration (not stiff; with psi-only right-hand sides the corrector is explicit).
//
// Thread safety: one object owns its SUNContext and CVODES memory and reuses them across calls
// (CVodeReInit): never share one object between threads; give each thread (or curve) its own.
#include <array>
#include <memory>
#include <span>

namespace munsat::tablegen {

// The integrals along the meridian, psi from psi0 to psi1 (dimensionless, lengths / R2).
struct MeridianIntegrals {
  double axial_length = 0.0;     // L = int dz
  double rho_end = 0.0;          // rho at psi1 (first integral; compare with sin(delta2))
  double volume_integral = 0.0;  // int pi rho^2 dz
  double area = 0.0;             // A = int 2 pi rho ds
  double saw_axial = 0.0;        // int 2 pi rho cos^2 psi ds  (= A - nn_ax)
  double saw_transverse = 0.0;   // int pi rho (1 + sin^2 psi) ds (= A - nn_tr)
  double dlength_dforce = 0.0;   // int d/dF (dz/dpsi) dpsi at fixed psi, rho = rho(psi; F*)
  double dvolume_dforce = 0.0;   // int d/dF (pi rho^2 dz/dpsi) dpsi at fixed psi
  long steps = 0;                // CVODES internal steps
};

// Per-call accuracy: CVODES relative tolerance and the magnitudes from which the absolute
// tolerances are set (absolute = rel_tol * kAbsFraction * scale, each integral being positive).
struct MeridianTolerances {
  double rel_tol = 1e-10;
  std::array<double, 7> integral_scale{};  // z, then the six quadratures in the order above
};

// One meridian of a batch (integrate_batch): its psi interval, first integral and the magnitudes for
// its absolute tolerances (as MeridianTolerances::integral_scale).
struct MeridianSegment {
  double psi0 = 0.0, psi1 = 0.0, force = 0.0;
  std::array<double, 7> integral_scale{};
};

class MeridianIntegrator {
 public:
  MeridianIntegrator();
  ~MeridianIntegrator();
  MeridianIntegrator(MeridianIntegrator&&) noexcept;
  MeridianIntegrator& operator=(MeridianIntegrator&&) noexcept;
  MeridianIntegrator(const MeridianIntegrator&) = delete;
  MeridianIntegrator& operator=(const MeridianIntegrator&) = delete;

  // Integrate the meridian of first integral F* > 0 from (psi0, z = 0) to psi1 > psi0 (rad). Throws
  // std::runtime_error on a CVODES failure (the message names the function and its flag).
  MeridianIntegrals integrate(double psi0_rad, double psi1_rad, double force, double ustar,
                              const MeridianTolerances& tol);
  // A batch of meridians of one u* (a family's curve) in ONE CVODES integration, so that CVODES's
  // per-step bookkeeping is paid once for all of them: meridian k runs over its own
  // [psi0_k, psi1_k], mapped to a common t in [0, 1] (psi = psi0_k + t (psi1_k - psi0_k), each
  // right-hand side scaled by the interval length). One state vector of 7N entries, bridge-major
  // (z_k and its six integrals: with t-only right-hand sides the integrals are states like z, which
  // spares CVODES a second Nordsieck array for quadratures), and a corrector that applies the
  // explicit Adams-Moulton formula once (no fixed-point iteration). Error control per bridge: the
  // error norm is the largest over the bridges of max(|z error| w, WRMS of its integrals' errors),
  // the norm a single integrate() applies (CVODES takes the larger of the state and the quadrature
  // norms), not one WRMS norm over all 7N entries (which would let one bridge's error hide among
  // the others'); every bridge meets a single solve's local error test, the common step is the one
  // the hardest bridge needs (so the global errors differ from single solves' by a small factor
  // either way). out.size() == segments.size(); out[k].steps is the batch's step count.
  // family_derivatives = false leaves out the two F-derivative integrals (dlength_dforce,
  // dvolume_dforce: NaN in out), i.e. 5 entries per bridge instead of 7 (for callers that need the
  // bridges, not d/d delta1 along the family). Throws as integrate(), std::invalid_argument naming
  // the offending entry.
  void integrate_batch(std::span<const MeridianSegment> segments, double ustar, double rel_tol,
                       std::span<MeridianIntegrals> out, bool family_derivatives = true);

  // rho(psi) from the first integral: 2 F* / (cos psi + sqrt(cos^2 psi + 2 u* F*)).
  static double rho_at(double psi, double force, double ustar);

  // The integrands at (psi, rho): d/dpsi of [z, rho] and of the six quadratures (rho on the
  // meridian is rho_at(psi, F*, u*)).
  static void state_rates(double psi, double rho, double ustar, double rates[2]);
  static void quadrature_rates(double psi, double rho, double ustar, double rates[6]);

 private:
  struct Impl;
  struct Batch;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<Batch> batch_;  // CVODES memory for integrate_batch, rebuilt when N changes
};

}  // namespace munsat::tablegen
