// CVODES set-up follows the SUNDIALS cvodes examples: SUNContext, serial N_Vectors, Adams with a
// fixed-point nonlinear solver, error-controlled quadratures; every return flag is checked. Builds
// with SUNDIALS 6 (Debian's 6.4) and 7: the two places where their APIs differ (the context's
// communicator, the error handler) are new_context() and capture_errors().
#include "tablegen/meridian_integrator.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/exit_status.hpp"

namespace munsat::tablegen {
namespace {

constexpr int kStates = 1;       // z (rho(psi) from the first integral)
constexpr int kQuadratures = 6;  // volume, area, saw_axial, saw_transverse, dL/dF, dV/dF
// Absolute tolerance = rel_tol * kAbsFraction * (typical magnitude): every integrand is positive,
// so relative control carries the error budget once an integral has grown.
constexpr double kAbsFraction = 1e-3;
// The right-hand sides depend on psi only, so the Adams corrector equation is explicit and its first
// fixed-point iterate is its exact solution: a convergence coefficient this large accepts it
// without the (pointless) second iteration that the default 0.1 asks for near the error limit.
constexpr double kNonlinConvCoef = 1e10;
constexpr long kMaxSteps = 200000;
constexpr double pi = std::numbers::pi;

void check_flag(int flag, const char* function, const std::string& last_message) {
  if (flag < 0) {
    throw RunFailure(std::string("CVODES ") + function + " failed with flag " + std::to_string(flag) +
                             (last_message.empty() ? "" : ": " + last_message));
  }
}

#if SUNDIALS_VERSION_MAJOR >= 7
const SUNComm kNoComm = SUN_COMM_NULL;  // MPI_COMM_NULL in an MPI build: not a constant expression
#else
constexpr std::nullptr_t kNoComm = nullptr;
#endif

SUNContext new_context() {
  SUNContext context = nullptr;
  check_flag(SUNContext_Create(kNoComm, &context), "SUNContext_Create", "");
  return context;
}

// CVODES's error messages go to *message (used to complete the exception of a failed call) instead
// of stderr: through the context's handler stack (SUNDIALS 7) or the integrator's handler (6).
#if SUNDIALS_VERSION_MAJOR >= 7
void store_message(int, const char* function, const char*, const char* msg, SUNErrCode, void* data, SUNContext) {
  *static_cast<std::string*>(data) = std::string(function) + ": " + msg;
}
void capture_errors(SUNContext context, void*, std::string* message) {
  check_flag(SUNContext_ClearErrHandlers(context), "SUNContext_ClearErrHandlers", "");
  check_flag(SUNContext_PushErrHandler(context, &store_message, message), "SUNContext_PushErrHandler", "");
}
#else
void store_message(int, const char* module, const char* function, char* msg, void* data) {
  *static_cast<std::string*>(data) = std::string(module) + "." + function + ": " + msg;
}
void capture_errors(SUNContext, void* cvode, std::string* message) {
  check_flag(CVodeSetErrHandlerFn(cvode, &store_message, message), "CVodeSetErrHandlerFn", "");
}
#endif

template <class T>
T* check_pointer(T* p, const char* function) {
  if (p == nullptr) throw std::runtime_error(std::string("SUNDIALS ") + function + " returned NULL");
  return p;
}

// The vectors of a single integration have 1 and 6 entries: plain scalar loops there; a batch's
// vectors have 7N entries: vectorised loops (same results, see the .inc file).
#define MUNSAT_SCALAR_LOOP __attribute__((optimize("no-tree-vectorize")))
namespace scalar {
#define MUNSAT_KERNEL MUNSAT_SCALAR_LOOP
#include "tablegen/meridian_integrator_kernels.inc"
#undef MUNSAT_KERNEL
}  // namespace scalar
namespace vectorised {
#define MUNSAT_KERNEL
#include "tablegen/meridian_integrator_kernels.inc"
#undef MUNSAT_KERNEL
}  // namespace vectorised

// The batch's error norm (integrate_batch). The batch vector is N blocks of 7 entries, bridge k's
// [z, its six quadratures]; a single integrate() tests max(|z error| w, WRMS norm of its six
// quadrature errors) (CVODES with error-controlled quadratures takes the larger of the state and the
// quadrature norms). This norm is the largest of that same quantity over the N bridges, so every
// bridge meets the local error test of a single solve (for N = 1 it is the single solve's norm).
// B = 7 with the two F-derivative integrals, 5 without (MeridianIntegrator::integrate_batch).
constexpr int kBlock = kStates + kQuadratures;
constexpr int kBlockNoDerivatives = kBlock - 2;
template <int B>
MUNSAT_SCALAR_LOOP double per_bridge_max_norm(N_Vector x, N_Vector w) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  const double* wd = NV_DATA_S(w);
  double worst = 0.0;  // squared
  for (sunindextype i = 0; i < n; i += B) {
    const double pz = xd[i] * wd[i];
    double sum = 0.0;
    for (int j = 1; j < B; ++j) {
      const double p = xd[i + j] * wd[i + j];
      sum += p * p;
    }
    worst = std::max({worst, pz * pz, sum / static_cast<double>(B - 1)});
  }
  return std::sqrt(worst);
}

template <int B>
void use_batch_kernels(N_Vector v) {
  vectorised::use_lean_kernels(v);
  v->ops->nvwrmsnorm = &per_bridge_max_norm<B>;
  // The fused array version would apply the plain WRMS norm; without it SUNDIALS loops over
  // nvwrmsnorm. The masked norm (constraints, not used here) is disabled rather than left plain.
  v->ops->nvwrmsnormvectorarray = nullptr;
  v->ops->nvwrmsnormmask = nullptr;
}

// The corrector of a batch (integrate_batch): with right-hand sides that depend on t only, the Adams
// corrector equation ycor = G(ycor) has G independent of ycor, so one application of CVODES's own
// fixed-point function G to the zero initial correction (CVODES zeroes it before each solve) is its
// exact solution. This SUNNonlinearSolver does exactly that and calls CVODES's convergence test
// once (it sets the correction norm CVODES uses in its error test), skipping the copies and the
// difference vector of the generic fixed-point solver's iteration. Results are bitwise those of
// SUNNonlinSol_FixedPoint stopping after its first iterate (ycor - 0 = ycor exactly).
struct ExplicitCorrector {
  SUNNonlinSolSysFn sys = nullptr;
  SUNNonlinSolConvTestFn ctest = nullptr;
  void* ctest_data = nullptr;
  long iters = 0, conv_fails = 0;
};
ExplicitCorrector& corrector(SUNNonlinearSolver nls) { return *static_cast<ExplicitCorrector*>(nls->content); }
SUNNonlinearSolver_Type corrector_type(SUNNonlinearSolver) { return SUNNONLINEARSOLVER_FIXEDPOINT; }
int corrector_initialize(SUNNonlinearSolver) { return SUN_NLS_SUCCESS; }
int corrector_solve(SUNNonlinearSolver nls, N_Vector, N_Vector ycor, N_Vector w, double tol, sunbooleantype, void* mem) {
  ExplicitCorrector& c = corrector(nls);
  c.iters = 1;
  const int flag = c.sys(ycor, ycor, mem);  // ycor = G(0), in place (G reads ycor before writing)
  if (flag != SUN_NLS_SUCCESS) return flag;
  const int test = c.ctest(nls, ycor, ycor, tol, w, c.ctest_data);  // change from the zero guess = ycor
  if (test == SUN_NLS_CONTINUE) {
    ++c.conv_fails;
    return SUN_NLS_CONV_RECVR;
  }
  return test;
}
int corrector_free(SUNNonlinearSolver nls) {
  if (nls == nullptr) return SUN_NLS_SUCCESS;
  delete static_cast<ExplicitCorrector*>(nls->content);
  nls->content = nullptr;
  SUNNonlinSolFreeEmpty(nls);
  return SUN_NLS_SUCCESS;
}
int corrector_set_sys(SUNNonlinearSolver nls, SUNNonlinSolSysFn f) {
  corrector(nls).sys = f;
  return SUN_NLS_SUCCESS;
}
int corrector_set_ctest(SUNNonlinearSolver nls, SUNNonlinSolConvTestFn f, void* data) {
  corrector(nls).ctest = f;
  corrector(nls).ctest_data = data;
  return SUN_NLS_SUCCESS;
}
int corrector_set_max_iters(SUNNonlinearSolver, int) { return SUN_NLS_SUCCESS; }
int corrector_num_iters(SUNNonlinearSolver nls, long* n) {
  *n = corrector(nls).iters;
  return SUN_NLS_SUCCESS;
}
int corrector_cur_iter(SUNNonlinearSolver, int* m) {
  *m = 0;
  return SUN_NLS_SUCCESS;
}
int corrector_num_conv_fails(SUNNonlinearSolver nls, long* n) {
  *n = corrector(nls).conv_fails;
  return SUN_NLS_SUCCESS;
}
SUNNonlinearSolver new_explicit_corrector(SUNContext context) {
  SUNNonlinearSolver nls = check_pointer(SUNNonlinSolNewEmpty(context), "SUNNonlinSolNewEmpty");
  nls->content = new ExplicitCorrector();
  nls->ops->gettype = &corrector_type;
  nls->ops->initialize = &corrector_initialize;
  nls->ops->solve = &corrector_solve;
  nls->ops->free = &corrector_free;
  nls->ops->setsysfn = &corrector_set_sys;
  nls->ops->setctestfn = &corrector_set_ctest;
  nls->ops->setmaxiters = &corrector_set_max_iters;
  nls->ops->getnumiters = &corrector_num_iters;
  nls->ops->getcuriter = &corrector_cur_iter;
  nls->ops->getnumconvfails = &corrector_num_conv_fails;
  return nls;
}

// rho(psi) on the meridian from the first integral F* = rho cos psi + u*/2 rho^2: the positive root
// rho = 2 F* / (cos psi + sqrt(cos^2 psi + 2 u* F*)) (no cancellation for cos psi > 0, u* >= 0).
double rho_of(double c, double force, double ustar) { return 2.0 * force / (c + std::sqrt(c * c + 2.0 * ustar * force)); }

// The integrands from c = cos psi, s = sin psi (shared by the public functions and the CVODES
// callbacks, which reuse c, s and rho across the evaluations at one psi).
void state_rates_cs(double c, double s, double rho, double ustar, double rates[2]) {
  const double ds_dpsi = rho / (c + ustar * rho);
  rates[0] = c * ds_dpsi;  // dz/dpsi
  rates[1] = s * ds_dpsi;  // drho/dpsi
}

// The first four quadrature integrands (the bridge's integrals, without the two F-derivatives).
void bridge_rates_cs(double c, double s, double rho, double ustar, double rates[4]) {
  const double denom = c + ustar * rho;
  const double ds_dpsi = rho / denom;
  rates[0] = pi * rho * rho * c * ds_dpsi;        // pi rho^2 dz
  rates[1] = 2.0 * pi * rho * ds_dpsi;            // 2 pi rho ds
  rates[2] = 2.0 * pi * rho * c * c * ds_dpsi;    // 2 pi rho cos^2 psi ds
  rates[3] = pi * rho * (1.0 + s * s) * ds_dpsi;  // pi rho (1 + sin^2 psi) ds
}

void quadrature_rates_cs(double c, double s, double rho, double ustar, double rates[6]) {
  const double denom = c + ustar * rho;
  bridge_rates_cs(c, s, rho, ustar, rates);
  // At fixed psi the first integral F* = rho cos psi + u*/2 rho^2 gives d rho/dF = 1/denom, so
  // d/dF (c rho/denom) = c^2/denom^3 and d/dF (pi c rho^3/denom) = pi c rho^2 (3c + 2u* rho)/denom^3.
  const double inv3 = 1.0 / (denom * denom * denom);
  rates[4] = c * c * inv3;
  rates[5] = pi * c * rho * rho * (3.0 * c + 2.0 * ustar * rho) * inv3;
}

}  // namespace

void MeridianIntegrator::state_rates(double psi, double rho, double ustar, double rates[2]) {
  state_rates_cs(std::cos(psi), std::sin(psi), rho, ustar, rates);
}

void MeridianIntegrator::quadrature_rates(double psi, double rho, double ustar, double rates[6]) {
  quadrature_rates_cs(std::cos(psi), std::sin(psi), rho, ustar, rates);
}

struct MeridianIntegrator::Impl {
  SUNContext context = nullptr;
  void* cvode = nullptr;
  N_Vector y = nullptr, abs_tol = nullptr, quad = nullptr, quad_abs_tol = nullptr;
  SUNNonlinearSolver nonlinear_solver = nullptr;
  double ustar = 0.0, force = 0.0;
  // cos psi, sin psi and rho(psi) at the last psi seen: CVODES evaluates the state right-hand side
  // once or twice per step at the same psi (fixed-point iterations) and then the quadratures there.
  double at_psi = std::numeric_limits<double>::quiet_NaN(), at_cos = 1.0, at_sin = 0.0, at_rho = 0.0;
  std::string last_message;

  void point(double psi) {
    if (psi != at_psi) {
      at_psi = psi;
      at_cos = std::cos(psi);
      at_sin = std::sin(psi);
      at_rho = rho_of(at_cos, force, ustar);
    }
  }

  static int rhs(double psi, N_Vector, N_Vector ydot, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    self->point(psi);
    if (!(self->at_cos > 0.0)) return 1;  // recoverable: CVODES retries with a smaller step
    double rates[2];
    state_rates_cs(self->at_cos, self->at_sin, self->at_rho, self->ustar, rates);
    NV_Ith_S(ydot, 0) = rates[0];
    return 0;
  }
  static int quad_rhs(double psi, N_Vector, N_Vector qdot, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    self->point(psi);
    if (!(self->at_cos > 0.0)) return 1;
    quadrature_rates_cs(self->at_cos, self->at_sin, self->at_rho, self->ustar, N_VGetArrayPointer(qdot));
    return 0;
  }
  Impl() {
    context = new_context();
    y = check_pointer(N_VNew_Serial(kStates, context), "N_VNew_Serial");
    abs_tol = check_pointer(N_VNew_Serial(kStates, context), "N_VNew_Serial");
    quad = check_pointer(N_VNew_Serial(kQuadratures, context), "N_VNew_Serial");
    quad_abs_tol = check_pointer(N_VNew_Serial(kQuadratures, context), "N_VNew_Serial");
    // Fused vector operations (N_VLinearCombination, N_VScaleAddMulti, ...) cut the per-step call
    // overhead of the Nordsieck-array updates; CVODES clones its work vectors from these two.
    check_flag(N_VEnableFusedOps_Serial(y, SUNTRUE), "N_VEnableFusedOps_Serial", "");
    check_flag(N_VEnableFusedOps_Serial(quad, SUNTRUE), "N_VEnableFusedOps_Serial", "");
    scalar::use_lean_kernels(y);
    scalar::use_lean_kernels(quad);
    N_VConst(1.0, y);
    N_VConst(1e-12, abs_tol);
    N_VConst(0.0, quad);
    N_VConst(1e-12, quad_abs_tol);
    cvode = check_pointer(CVodeCreate(CV_ADAMS, context), "CVodeCreate");
    capture_errors(context, cvode, &last_message);
    check_flag(CVodeInit(cvode, &Impl::rhs, 0.0, y), "CVodeInit", last_message);
    check_flag(CVodeSetUserData(cvode, this), "CVodeSetUserData", last_message);
    check_flag(CVodeSVtolerances(cvode, 1e-10, abs_tol), "CVodeSVtolerances", last_message);
    check_flag(CVodeSetMaxNumSteps(cvode, kMaxSteps), "CVodeSetMaxNumSteps", last_message);
    nonlinear_solver = check_pointer(SUNNonlinSol_FixedPoint(y, 0, context), "SUNNonlinSol_FixedPoint");
    check_flag(CVodeSetNonlinearSolver(cvode, nonlinear_solver), "CVodeSetNonlinearSolver", last_message);
    check_flag(CVodeSetNonlinConvCoef(cvode, kNonlinConvCoef), "CVodeSetNonlinConvCoef", last_message);
    check_flag(CVodeQuadInit(cvode, &Impl::quad_rhs, quad), "CVodeQuadInit", last_message);
    check_flag(CVodeQuadSVtolerances(cvode, 1e-10, quad_abs_tol), "CVodeQuadSVtolerances", last_message);
    check_flag(CVodeSetQuadErrCon(cvode, SUNTRUE), "CVodeSetQuadErrCon", last_message);
  }
  ~Impl() {
    if (cvode != nullptr) CVodeFree(&cvode);
    if (nonlinear_solver != nullptr) SUNNonlinSolFree(nonlinear_solver);
    for (N_Vector v : {y, abs_tol, quad, quad_abs_tol})
      if (v != nullptr) N_VDestroy(v);
    if (context != nullptr) SUNContext_Free(&context);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

// CVODES memory for integrate_batch: one state vector of 7N entries, t in [0, 1] (own SUNContext, so
// it does not depend on Impl's lifetime). The six integrals of each bridge are states here, not
// CVODES quadratures: their right-hand sides depend on t only, exactly as the z's, so the (explicit)
// Adams corrector treats them alike, and CVODES runs one Nordsieck array, one predictor, one error
// test per step instead of a second set for the quadratures. The error test is per bridge and the
// same as a single integrate()'s (per_bridge_max_norm).
struct MeridianIntegrator::Batch {
  int n = 0;
  int block = kBlock;  // entries per bridge: z, then the integrals (kBlockNoDerivatives: without dL/dF, dV/dF)
  SUNContext context = nullptr;
  void* cvode = nullptr;
  N_Vector y = nullptr, abs_tol = nullptr;
  SUNNonlinearSolver nonlinear_solver = nullptr;
  double ustar = 0.0;
  std::vector<double> psi0, span, force;
  std::string last_message;

  static int rhs(double t, N_Vector, N_Vector ydot, void* user_data) {
    auto* self = static_cast<Batch*>(user_data);
    double* out = N_VGetArrayPointer(ydot);
    for (int k = 0; k < self->n; ++k) {
      const double psi = self->psi0[k] + t * self->span[k];
      const double c = std::cos(psi), s = std::sin(psi);
      if (!(c > 0.0)) return 1;  // recoverable: CVODES retries with a smaller step
      const double rho = rho_of(c, self->force[k], self->ustar);
      const int block = self->block;
      double* o = out + block * k;
      double rates[2], q[kQuadratures];
      state_rates_cs(c, s, rho, self->ustar, rates);
      if (block == kBlock) {
        quadrature_rates_cs(c, s, rho, self->ustar, q);
      } else {
        bridge_rates_cs(c, s, rho, self->ustar, q);
      }
      const double h = self->span[k];
      o[0] = h * rates[0];
      for (int j = 1; j < block; ++j) o[j] = h * q[j - 1];
    }
    return 0;
  }
  Batch(int count, int entries) : n(count), block(entries), psi0(count), span(count), force(count) {
    context = new_context();
    y = check_pointer(N_VNew_Serial(block * n, context), "N_VNew_Serial");
    abs_tol = check_pointer(N_VNew_Serial(block * n, context), "N_VNew_Serial");
    check_flag(N_VEnableFusedOps_Serial(y, SUNTRUE), "N_VEnableFusedOps_Serial", "");
    if (block == kBlock) {
      use_batch_kernels<kBlock>(y);
      use_batch_kernels<kBlock>(abs_tol);
    } else {
      use_batch_kernels<kBlockNoDerivatives>(y);
      use_batch_kernels<kBlockNoDerivatives>(abs_tol);
    }
    N_VConst(0.0, y);
    N_VConst(1e-12, abs_tol);
    cvode = check_pointer(CVodeCreate(CV_ADAMS, context), "CVodeCreate");
    capture_errors(context, cvode, &last_message);
    check_flag(CVodeInit(cvode, &Batch::rhs, 0.0, y), "CVodeInit", last_message);
    check_flag(CVodeSetUserData(cvode, this), "CVodeSetUserData", last_message);
    check_flag(CVodeSVtolerances(cvode, 1e-10, abs_tol), "CVodeSVtolerances", last_message);
    check_flag(CVodeSetMaxNumSteps(cvode, kMaxSteps), "CVodeSetMaxNumSteps", last_message);
    nonlinear_solver = new_explicit_corrector(context);
    check_flag(CVodeSetNonlinearSolver(cvode, nonlinear_solver), "CVodeSetNonlinearSolver", last_message);
    check_flag(CVodeSetNonlinConvCoef(cvode, kNonlinConvCoef), "CVodeSetNonlinConvCoef", last_message);
  }
  ~Batch() {
    if (cvode != nullptr) CVodeFree(&cvode);
    if (nonlinear_solver != nullptr) SUNNonlinSolFree(nonlinear_solver);
    for (N_Vector v : {y, abs_tol})
      if (v != nullptr) N_VDestroy(v);
    if (context != nullptr) SUNContext_Free(&context);
  }
  Batch(const Batch&) = delete;
  Batch& operator=(const Batch&) = delete;
};

MeridianIntegrator::MeridianIntegrator() = default;  // CVODES memories are made on first use
MeridianIntegrator::~MeridianIntegrator() = default;
MeridianIntegrator::MeridianIntegrator(MeridianIntegrator&&) noexcept = default;
MeridianIntegrator& MeridianIntegrator::operator=(MeridianIntegrator&&) noexcept = default;

double MeridianIntegrator::rho_at(double psi, double force, double ustar) { return rho_of(std::cos(psi), force, ustar); }

MeridianIntegrals MeridianIntegrator::integrate(double psi0_rad, double psi1_rad, double force, double ustar,
                                                const MeridianTolerances& tol) {
  if (!(psi1_rad > psi0_rad) || !(force > 0.0) || !(ustar >= 0.0)) {
    throw std::invalid_argument("MeridianIntegrator::integrate: needs psi1 > psi0, F* > 0, u* >= 0");
  }
  if (!impl_) impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.ustar = ustar;
  m.force = force;
  m.at_psi = std::numeric_limits<double>::quiet_NaN();
  m.last_message.clear();
  double* y = N_VGetArrayPointer(m.y);
  double* atol = N_VGetArrayPointer(m.abs_tol);
  double* qatol = N_VGetArrayPointer(m.quad_abs_tol);
  y[0] = 0.0;
  atol[0] = tol.rel_tol * kAbsFraction * tol.integral_scale[0];
  for (int k = 0; k < kQuadratures; ++k) qatol[k] = tol.rel_tol * kAbsFraction * tol.integral_scale[k + 1];
  N_VConst(0.0, m.quad);

  check_flag(CVodeReInit(m.cvode, psi0_rad, m.y), "CVodeReInit", m.last_message);
  check_flag(CVodeSVtolerances(m.cvode, tol.rel_tol, m.abs_tol), "CVodeSVtolerances", m.last_message);
  check_flag(CVodeQuadReInit(m.cvode, m.quad), "CVodeQuadReInit", m.last_message);
  check_flag(CVodeQuadSVtolerances(m.cvode, tol.rel_tol, m.quad_abs_tol), "CVodeQuadSVtolerances", m.last_message);
  check_flag(CVodeSetStopTime(m.cvode, psi1_rad), "CVodeSetStopTime", m.last_message);
  // CVODES estimates h0 from y0 and the weights; with z = 0 and all quadratures 0 at the start that
  // estimate is ~1e-12 and the order ramp-up costs dozens of steps. An order-1 step of size h
  // commits an error ~ h^2 |y''|/2, so h0 = sqrt(rel_tol) * span is a safe start (error test retries).
  check_flag(CVodeSetInitStep(m.cvode, std::sqrt(tol.rel_tol) * (psi1_rad - psi0_rad)), "CVodeSetInitStep", m.last_message);

  double psi_reached = psi0_rad;
  check_flag(CVode(m.cvode, psi1_rad, m.y, &psi_reached, CV_NORMAL), "CVode", m.last_message);
  check_flag(CVodeGetQuad(m.cvode, &psi_reached, m.quad), "CVodeGetQuad", m.last_message);
  long steps = 0;
  check_flag(CVodeGetNumSteps(m.cvode, &steps), "CVodeGetNumSteps", m.last_message);

  const double* q = N_VGetArrayPointer(m.quad);
  MeridianIntegrals out;
  out.axial_length = y[0];
  out.rho_end = rho_of(std::cos(psi1_rad), force, ustar);
  out.volume_integral = q[0];
  out.area = q[1];
  out.saw_axial = q[2];
  out.saw_transverse = q[3];
  out.dlength_dforce = q[4];
  out.dvolume_dforce = q[5];
  out.steps = steps;
  return out;
}

void MeridianIntegrator::integrate_batch(std::span<const MeridianSegment> segments, double ustar, double rel_tol,
                                         std::span<MeridianIntegrals> out, bool family_derivatives) {
  if (segments.empty() || out.size() != segments.size() || !(ustar >= 0.0)) {
    throw std::invalid_argument("MeridianIntegrator::integrate_batch: needs at least one segment, one output per segment, u* >= 0");
  }
  for (std::size_t k = 0; k < segments.size(); ++k) {
    if (!(segments[k].psi1 > segments[k].psi0) || !(segments[k].force > 0.0)) {
      throw std::invalid_argument("MeridianIntegrator::integrate_batch: segment " + std::to_string(k) +
                                  " needs psi1 > psi0, F* > 0");
    }
  }
  const int n = static_cast<int>(segments.size());
  const int block = family_derivatives ? kBlock : kBlockNoDerivatives;
  if (!batch_ || batch_->n != n || batch_->block != block) {
    batch_.reset();
    batch_ = std::make_unique<Batch>(n, block);
  }
  Batch& b = *batch_;
  b.ustar = ustar;
  b.last_message.clear();
  double* y = N_VGetArrayPointer(b.y);
  double* atol = N_VGetArrayPointer(b.abs_tol);
  for (int k = 0; k < n; ++k) {
    const MeridianSegment& seg = segments[k];
    b.psi0[k] = seg.psi0;
    b.span[k] = seg.psi1 - seg.psi0;
    b.force[k] = seg.force;
    // The same absolute tolerances as a single integrate() (the integrals are the same numbers in t).
    for (int j = 0; j < block; ++j) {
      y[block * k + j] = 0.0;
      atol[block * k + j] = rel_tol * kAbsFraction * seg.integral_scale[j];
    }
  }

  check_flag(CVodeReInit(b.cvode, 0.0, b.y), "CVodeReInit", b.last_message);
  check_flag(CVodeSVtolerances(b.cvode, rel_tol, b.abs_tol), "CVodeSVtolerances", b.last_message);
  check_flag(CVodeSetStopTime(b.cvode, 1.0), "CVodeSetStopTime", b.last_message);
  // As integrate(): h0 = sqrt(rel_tol) times the interval, which is 1 in t.
  check_flag(CVodeSetInitStep(b.cvode, std::sqrt(rel_tol)), "CVodeSetInitStep", b.last_message);

  double t_reached = 0.0;
  check_flag(CVode(b.cvode, 1.0, b.y, &t_reached, CV_NORMAL), "CVode", b.last_message);
  long steps = 0;
  check_flag(CVodeGetNumSteps(b.cvode, &steps), "CVodeGetNumSteps", b.last_message);

  for (int k = 0; k < n; ++k) {
    const double* yk = y + block * k;
    MeridianIntegrals& o = out[k];
    o.axial_length = yk[0];
    o.rho_end = rho_of(std::cos(segments[k].psi1), segments[k].force, ustar);
    o.volume_integral = yk[1];
    o.area = yk[2];
    o.saw_axial = yk[3];
    o.saw_transverse = yk[4];
    o.dlength_dforce = family_derivatives ? yk[5] : std::numeric_limits<double>::quiet_NaN();
    o.dvolume_dforce = family_derivatives ? yk[6] : std::numeric_limits<double>::quiet_NaN();
    o.steps = steps;
  }
}

}  // namespace munsat::tablegen
