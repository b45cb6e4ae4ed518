#include "cvode.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "band_lu.h"

namespace reservoir {

struct Cvode::Impl {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, atol = nullptr, q = nullptr;  // q: quadratures
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  std::string last_message;  // CVODE's own text of its last error
  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (atol) N_VDestroy(atol);
    if (q) N_VDestroy(q);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
  void check(int flag, const char* call, double t) {
    if (flag >= 0) return;
    char tbuf[64];
    std::snprintf(tbuf, sizeof tbuf, "%.9g", t);
    char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
    std::string msg = std::string("CVODE: ") + call + " failed with code " + std::to_string(flag) + " (" + (name ? name : "?") +
                      ") at t = " + tbuf + " s";
    std::free(name);
    if (!last_message.empty()) msg += ": " + last_message;
    last_message.clear();
    throw SolverError(msg);
  }
};

namespace {

// Debian 12's SUNDIALS (6.4.1) is compiled without optimisation, and CVODE spends much of a
// reservoir solve in its serial vector kernels and band LU.  The kernels CVODE calls per Newton
// iteration and step are replaced here by the same operations compiled with the project's flags:
// the serial vector's ops table (copied by every clone, so CVODE's own work vectors inherit it)
// and the band linear solver (band_lu.h on SUNBandMatrix storage).  Semantics are SUNDIALS' own;
// results agree to rounding.
namespace kernels {
inline double* data(N_Vector v) { return NV_DATA_S(v); }
inline sunindextype size(N_Vector v) { return NV_LENGTH_S(v); }

// z[i] = f(x[i]) and z[i] = f(x[i], y[i]), inlined
template <class F>
void unary(N_Vector x, N_Vector z, F f) {
  const double* xd = data(x);
  double* zd = data(z);
  const sunindextype n = size(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = f(xd[i]);
}
template <class F>
void binary(N_Vector x, N_Vector y, N_Vector z, F f) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  const sunindextype n = size(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = f(xd[i], yd[i]);
}

void linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  binary(x, y, z, [a, b](double u, double v) { return a * u + b * v; });
}
void constant(sunrealtype c, N_Vector z) { unary(z, z, [c](double) { return c; }); }
void prod(N_Vector x, N_Vector y, N_Vector z) {
  binary(x, y, z, [](double u, double v) { return u * v; });
}
void div(N_Vector x, N_Vector y, N_Vector z) {
  binary(x, y, z, [](double u, double v) { return u / v; });
}
void scale(sunrealtype c, N_Vector x, N_Vector z) { unary(x, z, [c](double u) { return c * u; }); }
void abs(N_Vector x, N_Vector z) { unary(x, z, [](double u) { return std::abs(u); }); }
void inv(N_Vector x, N_Vector z) { unary(x, z, [](double u) { return 1.0 / u; }); }
void add_const(N_Vector x, sunrealtype b, N_Vector z) { unary(x, z, [b](double u) { return u + b; }); }
void compare(sunrealtype c, N_Vector x, N_Vector z) {
  unary(x, z, [c](double u) { return std::abs(u) >= c ? 1.0 : 0.0; });
}
sunrealtype wrms_norm(N_Vector x, N_Vector w) {
  const double *xd = data(x), *wd = data(w);
  const sunindextype n = size(x);
  double sum = 0;
  for (sunindextype i = 0; i < n; ++i) sum += (xd[i] * wd[i]) * (xd[i] * wd[i]);
  return std::sqrt(sum / static_cast<double>(n));
}
sunrealtype max_norm(N_Vector x) {
  const double* xd = data(x);
  const sunindextype n = size(x);
  double m = 0;
  for (sunindextype i = 0; i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
}
// z = sum_k c[k] X[k] (z may be any X[k]: each entry reads all inputs before it is written)
int linear_combination(int nv, sunrealtype* c, N_Vector* X, N_Vector z) {
  if (nv < 1) return -1;
  double* zd = data(z);
  const sunindextype n = size(z);
  if (nv == 1) {
    scale(c[0], X[0], z);
    return 0;
  }
  if (nv == 2) {
    linear_sum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  // in groups of three vectors: one pass over z per group
  const double* x0 = data(X[0]);
  int k = 1;
  {
    const double *x1 = data(X[1]), *x2 = data(X[2]);
    const double c0 = c[0], c1 = c[1], c2 = c[2];
    for (sunindextype i = 0; i < n; ++i) zd[i] = c0 * x0[i] + c1 * x1[i] + c2 * x2[i];
    k = 3;
  }
  for (; k + 1 < nv; k += 2) {
    const double *xa = data(X[k]), *xb = data(X[k + 1]);
    const double ca = c[k], cb = c[k + 1];
    for (sunindextype i = 0; i < n; ++i) zd[i] += ca * xa[i] + cb * xb[i];
  }
  if (k < nv) {
    const double* xa = data(X[k]);
    const double ca = c[k];
    for (sunindextype i = 0; i < n; ++i) zd[i] += ca * xa[i];
  }
  return 0;
}
// Z[k] = a[k] x + Y[k]
int scale_add_multi(int nv, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nv < 1) return -1;
  const double* xd = data(x);
  const sunindextype n = size(x);
  for (int k = 0; k < nv; ++k) {
    const double* yd = data(Y[k]);
    double* zd = data(Z[k]);
    const double ak = a[k];
    for (sunindextype i = 0; i < n; ++i) zd[i] = ak * xd[i] + yd[i];
  }
  return 0;
}

// A serial vector whose hot operations are the ones above.
N_Vector optimised(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linear_sum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = abs;
  o->nvinv = inv;
  o->nvaddconst = add_const;
  o->nvcompare = compare;
  o->nvwrmsnorm = wrms_norm;
  o->nvmaxnorm = max_norm;
  o->nvlinearcombination = linear_combination;
  o->nvscaleaddmulti = scale_add_multi;
  return v;
}

// The band direct solver: LU of the SUNBandMatrix CVODE hands to setup, solved in place.
struct BandSolver {
  std::vector<std::int64_t> pivots;
  int last_flag = SUNLS_SUCCESS;
};
BandSolver* content(SUNLinearSolver s) { return static_cast<BandSolver*>(s->content); }

SUNLinearSolver band_solver(sunindextype n, SUNContext ctx) {
  SUNLinearSolver s = SUNLinSolNewEmpty(ctx);
  if (!s) return nullptr;
  s->content = new BandSolver{std::vector<std::int64_t>(static_cast<size_t>(n)), SUNLS_SUCCESS};
  s->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
  s->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
  s->ops->initialize = [](SUNLinearSolver ls) { return content(ls)->last_flag = SUNLS_SUCCESS; };
  s->ops->setup = [](SUNLinearSolver ls, SUNMatrix A) {
    BandSolver& b = *content(ls);
    if (SUNMatGetID(A) != SUNMATRIX_BAND || SM_COLUMNS_B(A) != static_cast<sunindextype>(b.pivots.size()))
      return b.last_flag = SUNLS_ILL_INPUT;
    const long zero_pivot =
        band_lu_factor(SM_COLS_B(A), SM_COLUMNS_B(A), SM_UBAND_B(A), SM_LBAND_B(A), SM_SUBAND_B(A), b.pivots.data());
    return b.last_flag = zero_pivot > 0 ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;  // > 0: recoverable
  };
  s->ops->solve = [](SUNLinearSolver ls, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype) {
    BandSolver& c = *content(ls);
    scale(1.0, b, x);
    band_lu_solve(SM_COLS_B(A), SM_COLUMNS_B(A), SM_LBAND_B(A), SM_SUBAND_B(A), c.pivots.data(), NV_DATA_S(x));
    return c.last_flag = SUNLS_SUCCESS;
  };
  s->ops->lastflag = [](SUNLinearSolver ls) { return static_cast<sunindextype>(content(ls)->last_flag); };
  s->ops->free = [](SUNLinearSolver ls) {
    if (!ls) return 0;
    delete content(ls);
    ls->content = nullptr;
    SUNLinSolFreeEmpty(ls);
    return 0;
  };
  return s;
}
}  // namespace kernels
}  // namespace

namespace {
template <class P>
P* check_ptr(P* p, const char* call) {
  if (!p) throw SolverError(std::string("CVODE: ") + call + " returned no object (out of memory?)");
  return p;
}
}  // namespace

Cvode::Cvode(Rhs rhs, const std::vector<double>& y0, double t0, double rtol, double atol)
    : Cvode(std::move(rhs), y0, t0, CvodeOptions{rtol, {atol}}) {}

Cvode::Cvode(Rhs rhs, const std::vector<double>& y0, double t0, const CvodeOptions& o)
    : impl_(std::make_unique<Impl>()), rhs_(std::move(rhs)), y_(y0), t_(t0) {
  Impl& m = *impl_;
  m.check(SUNContext_Create(nullptr, &m.ctx), "SUNContext_Create", t0);
  const auto n = static_cast<sunindextype>(y0.size());
  m.y = kernels::optimised(check_ptr(N_VNew_Serial(n, m.ctx), "N_VNew_Serial"));
  for (sunindextype k = 0; k < n; ++k) NV_Ith_S(m.y, k) = y0[static_cast<size_t>(k)];
  m.mem = check_ptr(CVodeCreate(CV_BDF, m.ctx), "CVodeCreate");
  // CVODE's message goes into the exception instead of stderr.
  m.check(CVodeSetErrHandlerFn(
              m.mem,
              [](int, const char* module, const char* function, char* msg, void* data) {
                static_cast<Impl*>(data)->last_message = std::string(function) + ": " + msg;
              },
              &m),
          "CVodeSetErrHandlerFn", t0);
  auto f = [](sunrealtype t, N_Vector y, N_Vector ydot, void* self) -> int {
    return static_cast<Cvode*>(self)->rhs_(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  };
  m.check(CVodeInit(m.mem, f, t0, m.y), "CVodeInit", t0);
  m.check(CVodeSetUserData(m.mem, this), "CVodeSetUserData", t0);
  if (o.atol.size() == 1) {
    m.check(CVodeSStolerances(m.mem, o.rtol, o.atol[0]), "CVodeSStolerances", t0);
  } else {
    if (o.atol.size() != y0.size())
      throw SolverError("CVODE: " + std::to_string(o.atol.size()) + " absolute tolerances for " +
                        std::to_string(y0.size()) + " components");
    m.atol = kernels::optimised(check_ptr(N_VNew_Serial(n, m.ctx), "N_VNew_Serial"));
    for (sunindextype k = 0; k < n; ++k) NV_Ith_S(m.atol, k) = o.atol[static_cast<size_t>(k)];
    m.check(CVodeSVtolerances(m.mem, o.rtol, m.atol), "CVodeSVtolerances", t0);
  }
  if (o.lower_bandwidth >= 0 && o.upper_bandwidth >= 0) {
    m.A = check_ptr(SUNBandMatrix(n, o.upper_bandwidth, o.lower_bandwidth, m.ctx), "SUNBandMatrix");
    m.LS = check_ptr(kernels::band_solver(n, m.ctx), "band linear solver");
  } else {
    m.A = check_ptr(SUNDenseMatrix(n, n, m.ctx), "SUNDenseMatrix");
    m.LS = check_ptr(SUNLinSol_Dense(m.y, m.A, m.ctx), "SUNLinSol_Dense");
  }
  m.check(CVodeSetLinearSolver(m.mem, m.LS, m.A), "CVodeSetLinearSolver", t0);
  m.check(CVodeSetMaxNumSteps(m.mem, o.max_steps), "CVodeSetMaxNumSteps", t0);
  max_steps_ = o.max_steps;
  if (o.exact_linear_invariants) m.check(CVodeSetDeltaGammaMaxLSetup(m.mem, 0.0), "CVodeSetDeltaGammaMaxLSetup", t0);
  if (o.max_step > 0) m.check(CVodeSetMaxStep(m.mem, o.max_step), "CVodeSetMaxStep", t0);
}

Cvode::~Cvode() = default;

void Cvode::set_band_jacobian(BandJacobian jac) {
  jac_ = std::move(jac);
  auto fn = [](sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* self, N_Vector, N_Vector, N_Vector) -> int {
    auto* c = static_cast<Cvode*>(self);
    return c->jac_(t, N_VGetArrayPointer(y), [J](long i, long j, double v) { SM_ELEMENT_B(J, i, j) = v; });
  };
  impl_->check(CVodeSetJacFn(impl_->mem, fn), "CVodeSetJacFn", t_);
}

void Cvode::set_roots(int count, Roots roots) {
  roots_ = std::move(roots);
  auto g = [](sunrealtype t, N_Vector y, sunrealtype* gout, void* self) -> int {
    return static_cast<Cvode*>(self)->roots_(t, N_VGetArrayPointer(y), gout);
  };
  impl_->check(CVodeRootInit(impl_->mem, count, g), "CVodeRootInit", t_);
}

void Cvode::set_quadratures(const std::vector<double>& q0, QuadRhs rhs) {
  Impl& m = *impl_;
  quad_rhs_ = std::move(rhs);
  q_ = q0;
  m.q = kernels::optimised(check_ptr(N_VNew_Serial(static_cast<sunindextype>(q0.size()), m.ctx), "N_VNew_Serial"));
  for (size_t k = 0; k < q0.size(); ++k) NV_Ith_S(m.q, static_cast<sunindextype>(k)) = q0[k];
  auto fq = [](sunrealtype t, N_Vector y, N_Vector qdot, void* self) -> int {
    return static_cast<Cvode*>(self)->quad_rhs_(t, N_VGetArrayPointer(y), N_VGetArrayPointer(qdot));
  };
  m.check(CVodeQuadInit(m.mem, fq, m.q), "CVodeQuadInit", t_);
}

void Cvode::read_quadratures(double t, bool interpolate) {
  if (q_.empty()) return;
  Impl& m = *impl_;
  if (interpolate) {
    m.check(CVodeGetQuadDky(m.mem, t, 0, m.q), "CVodeGetQuadDky", t);
  } else {
    sunrealtype tret = t;
    m.check(CVodeGetQuad(m.mem, &tret, m.q), "CVodeGetQuad", t);
  }
  for (size_t k = 0; k < q_.size(); ++k) q_[k] = NV_Ith_S(m.q, static_cast<sunindextype>(k));
}

void Cvode::reinit(double t, const std::vector<double>& y) {
  Impl& m = *impl_;
  for (size_t k = 0; k < y.size(); ++k) NV_Ith_S(m.y, static_cast<sunindextype>(k)) = y[k];
  carried_ = stats();
  m.check(CVodeReInit(m.mem, t, m.y), "CVodeReInit", t);
  if (!q_.empty()) {
    for (size_t k = 0; k < q_.size(); ++k) NV_Ith_S(m.q, static_cast<sunindextype>(k)) = q_[k];
    m.check(CVodeQuadReInit(m.mem, m.q), "CVodeQuadReInit", t);
  }
  pending_ = pending_root_ = false;
  t_ = t;
  y_ = y;
}

const std::vector<double>& Cvode::advance(double t_out, const StepHook& after_step, bool stop_at_t_out) {
  Impl& m = *impl_;
  sunrealtype t = t_;
  auto copy_out = [&](N_Vector v) {
    for (size_t k = 0; k < y_.size(); ++k) y_[k] = NV_Ith_S(v, static_cast<sunindextype>(k));
  };
  if (!after_step) {
    const int flag = CVode(m.mem, t_out, m.y, &t, CV_NORMAL);
    t_ = t;
    m.check(flag, "CVode", t);
    root_found_ = flag == CV_ROOT_RETURN;
    copy_out(m.y);
    read_quadratures(t_, false);
    return y_;
  }
  // the step that passed the last output: its history update (or its root) is due now
  if (pending_ && pending_t_ > t_out) {  // that step covers this output too
    m.check(CVodeGetDky(m.mem, t_out, 0, m.y), "CVodeGetDky", t_out);
    copy_out(m.y);
    t_ = t_out;
    root_found_ = false;
    read_quadratures(t_out, true);
    return y_;
  }
  if (pending_) {
    pending_ = false;
    if (pending_root_) {
      pending_root_ = false;
      t_ = pending_t_;
      y_ = pending_y_;
      q_ = pending_q_;
      root_found_ = true;
      after_step(t_, y_.data());
      return y_;
    }
    after_step(pending_t_, pending_y_.data());
  }
  if (stop_at_t_out) m.check(CVodeSetStopTime(m.mem, t_out), "CVodeSetStopTime", t);
  for (long step = 0;; ++step) {
    if (step >= max_steps_)
      throw SolverError(fmt::format("CVode failed with CV_TOO_MUCH_WORK at t = {:.6g} s: {} steps without reaching t = {:.6g} s",
                                    static_cast<double>(t), max_steps_, t_out));
    const int flag = CVode(m.mem, t_out, m.y, &t, CV_ONE_STEP);
    m.check(flag, "CVode", t);
    root_found_ = flag == CV_ROOT_RETURN;
    if (t > t_out) {
      // past the output: the state there by CVODE's interpolant (of this step, taken with the
      // history before it), the step's own update deferred
      pending_ = true;
      pending_root_ = root_found_;  // a root past the output: returned by the next call
      root_found_ = false;
      pending_t_ = t;
      pending_y_.resize(y_.size());
      for (size_t k = 0; k < y_.size(); ++k) pending_y_[k] = NV_Ith_S(m.y, static_cast<sunindextype>(k));
      if (pending_root_) {
        read_quadratures(t, false);  // at the root
        pending_q_ = q_;
      }
      m.check(CVodeGetDky(m.mem, t_out, 0, m.y), "CVodeGetDky", t_out);
      copy_out(m.y);
      read_quadratures(t_out, true);
      // m.y is CVODE's output vector only: the integrator keeps its own state
      t_ = t_out;
      return y_;
    }
    t_ = t;
    copy_out(m.y);
    read_quadratures(t_, false);
    after_step(t_, y_.data());
    if (root_found_ || flag == CV_TSTOP_RETURN || t_ >= t_out) return y_;
  }
}

CvodeStats Cvode::stats() const {
  CvodeStats s;
  void* mem = impl_->mem;
  CVodeGetNumSteps(mem, &s.steps);
  CVodeGetNumRhsEvals(mem, &s.rhs_evals);
  CVodeGetNumNonlinSolvIters(mem, &s.newton_iters);
  CVodeGetNumNonlinSolvConvFails(mem, &s.newton_conv_fails);
  CVodeGetNumJacEvals(mem, &s.jac_evals);
  CVodeGetNumLinRhsEvals(mem, &s.jac_rhs_evals);
  CVodeGetNumLinSolvSetups(mem, &s.lin_setups);
  CVodeGetNumErrTestFails(mem, &s.error_test_fails);
  CVodeGetLastStep(mem, &s.last_step_s);
  s.steps += carried_.steps;
  s.rhs_evals += carried_.rhs_evals;
  s.newton_iters += carried_.newton_iters;
  s.newton_conv_fails += carried_.newton_conv_fails;
  s.jac_evals += carried_.jac_evals;
  s.jac_rhs_evals += carried_.jac_rhs_evals;
  s.lin_setups += carried_.lin_setups;
  s.error_test_fails += carried_.error_test_fails;
  return s;
}

}  // namespace reservoir
