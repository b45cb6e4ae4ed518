#include "cvode.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <string>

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
  m.y = check_ptr(N_VNew_Serial(n, m.ctx), "N_VNew_Serial");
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
    m.atol = check_ptr(N_VNew_Serial(n, m.ctx), "N_VNew_Serial");
    for (sunindextype k = 0; k < n; ++k) NV_Ith_S(m.atol, k) = o.atol[static_cast<size_t>(k)];
    m.check(CVodeSVtolerances(m.mem, o.rtol, m.atol), "CVodeSVtolerances", t0);
  }
  if (o.lower_bandwidth >= 0 && o.upper_bandwidth >= 0) {
    m.A = check_ptr(SUNBandMatrix(n, o.upper_bandwidth, o.lower_bandwidth, m.ctx), "SUNBandMatrix");
    m.LS = check_ptr(SUNLinSol_Band(m.y, m.A, m.ctx), "SUNLinSol_Band");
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
  m.q = check_ptr(N_VNew_Serial(static_cast<sunindextype>(q0.size()), m.ctx), "N_VNew_Serial");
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
