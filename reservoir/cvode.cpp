#include "cvode.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <string>

namespace reservoir {
namespace {
void check(int flag, const char* call, double t) {
  if (flag < 0)
    throw SolverError(std::string("CVODE: ") + call + " failed with code " + std::to_string(flag) + " (" +
                      CVodeGetReturnFlagName(flag) + ") at t = " + std::to_string(t) + " s");
}
template <class P>
P* check_ptr(P* p, const char* call) {
  if (!p) throw SolverError(std::string("CVODE: ") + call + " returned no object (out of memory?)");
  return p;
}
}  // namespace

struct Cvode::Impl {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

Cvode::Cvode(Rhs rhs, const std::vector<double>& y0, double t0, double rtol, double atol)
    : impl_(std::make_unique<Impl>()), rhs_(std::move(rhs)), y_(y0), t_(t0) {
  Impl& m = *impl_;
  check(SUNContext_Create(nullptr, &m.ctx), "SUNContext_Create", t0);
  const auto n = static_cast<sunindextype>(y0.size());
  m.y = check_ptr(N_VNew_Serial(n, m.ctx), "N_VNew_Serial");
  for (sunindextype k = 0; k < n; ++k) NV_Ith_S(m.y, k) = y0[static_cast<size_t>(k)];
  m.mem = check_ptr(CVodeCreate(CV_BDF, m.ctx), "CVodeCreate");
  auto f = [](sunrealtype t, N_Vector y, N_Vector ydot, void* self) -> int {
    return static_cast<Cvode*>(self)->rhs_(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  };
  check(CVodeInit(m.mem, f, t0, m.y), "CVodeInit", t0);
  check(CVodeSetUserData(m.mem, this), "CVodeSetUserData", t0);
  check(CVodeSStolerances(m.mem, rtol, atol), "CVodeSStolerances", t0);
  m.A = check_ptr(SUNDenseMatrix(n, n, m.ctx), "SUNDenseMatrix");
  m.LS = check_ptr(SUNLinSol_Dense(m.y, m.A, m.ctx), "SUNLinSol_Dense");
  check(CVodeSetLinearSolver(m.mem, m.LS, m.A), "CVodeSetLinearSolver", t0);
}

Cvode::~Cvode() = default;

const std::vector<double>& Cvode::advance(double t_out) {
  Impl& m = *impl_;
  sunrealtype t = t_;
  check(CVode(m.mem, t_out, m.y, &t, CV_NORMAL), "CVode", t);
  t_ = t;
  for (size_t k = 0; k < y_.size(); ++k) y_[k] = NV_Ith_S(m.y, static_cast<sunindextype>(k));
  return y_;
}

CvodeStats Cvode::stats() const {
  CvodeStats s;
  CVodeGetNumSteps(impl_->mem, &s.steps);
  CVodeGetNumRhsEvals(impl_->mem, &s.rhs_evals);
  CVodeGetNumNonlinSolvIters(impl_->mem, &s.newton_iters);
  CVodeGetNumJacEvals(impl_->mem, &s.jac_evals);
  CVodeGetNumErrTestFails(impl_->mem, &s.error_test_fails);
  return s;
}

}  // namespace reservoir
