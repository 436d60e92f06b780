#include "simmodheli/numerics/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <limits>

#include "simmodheli/errors.hpp"
#include "sundials_support.hpp"

namespace simmodheli {

namespace {

struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
struct NonlinearSolverDeleter {
  void operator()(_generic_SUNNonlinearSolver* s) const { SUNNonlinSolFree(s); }
};

const sundials::SolverCalls kCvode{"CVODE", &CVodeGetCurrentTime, &CVodeGetReturnFlagName};

// SUNDIALS 6's fixed-point solver (Adams) breaks out of its iteration when the system
// function, CVODE's wrapper of our right-hand side, fails, and then reports a convergence
// failure (SUN_NLS_CONV_RECVR) whether the failure was recoverable or fatal (SUNDIALS 7
// returns the function's own code). CVODE then retries ever smaller steps toward the
// failure until max_steps. Its solve, wrapped: a recoverable return after one of our
// callbacks returned -1 is the fatal CV_RHSFUNC_FAIL it was (`mem` is CVODE's memory).
int fixed_point_solve(SUNNonlinearSolver nls, N_Vector y0, N_Vector ycor, N_Vector w, realtype tol,
                      booleantype call_setup, void* mem) {
  const int flag = SUNNonlinSolSolve_FixedPoint(nls, y0, ycor, w, tol, call_setup, mem);
  void* user = nullptr;
  if (flag > 0 && CVodeGetUserData(mem, &user) == CV_SUCCESS && user && static_cast<sundials::Callbacks*>(user)->fatal)
    return CV_RHSFUNC_FAIL;
  return flag;
}

// The counters (not the last step and order) of b added to a: CVodeReInit zeroes CVODE's.
void add_counts(IntegratorStats& a, const IntegratorStats& b) {
  a.steps += b.steps;
  a.rhs_evals += b.rhs_evals;
  a.jac_evals += b.jac_evals;
  a.error_test_failures += b.error_test_failures;
  a.nonlinear_iterations += b.nonlinear_iterations;
  a.nonlinear_convergence_failures += b.nonlinear_convergence_failures;
  a.linear_solver_setups += b.linear_solver_setups;
  a.rhs_evals_for_jacobian += b.rhs_evals_for_jacobian;
  a.stability_order_reductions += b.stability_order_reductions;
}

}  // namespace

struct CvodeIntegrator::Impl {
  // Declaration order matters: the context first, destroyed last.
  sundials::Context ctx;
  sundials::Vector y;
  sundials::Vector abstol;
  sundials::Matrix A;
  sundials::LinearSolver LS;
  std::unique_ptr<_generic_SUNNonlinearSolver, NonlinearSolverDeleter> NLS;
  std::unique_ptr<void, CvodeDeleter> mem;

  sundials::Callbacks cb;
  IntegratorStats base;       // counters accumulated before the last reinit
  double initial_step = 0.0;  // the option, restored at reinit
  Method method = Method::Bdf;

  IntegratorStats current_counts() const;
  [[noreturn]] void fail(const char* function, int flag) { cb.fail(kCvode, mem.get(), function, flag); }
  void check(const char* function, int flag) { cb.check(kCvode, mem.get(), function, flag); }
  // SUNDIALS 6.4 has no CVodeClearStopTime; a stop time at the largest double disables it.
  void clear_stop() {
    CVodeSetStopTime(mem.get(), std::numeric_limits<double>::max());
    stop_set = false;
  }
  bool stop_set = false;  // a stop time of step_toward is still set
};

IntegratorStats CvodeIntegrator::Impl::current_counts() const {
  IntegratorStats s;
  void* m = mem.get();
  long v = 0;
  if (CVodeGetNumSteps(m, &v) == CV_SUCCESS) s.steps = v;
  if (CVodeGetNumRhsEvals(m, &v) == CV_SUCCESS) s.rhs_evals = v;
  if (CVodeGetNumErrTestFails(m, &v) == CV_SUCCESS) s.error_test_failures = v;
  if (CVodeGetNumNonlinSolvIters(m, &v) == CV_SUCCESS) s.nonlinear_iterations = v;
  if (CVodeGetNumNonlinSolvConvFails(m, &v) == CV_SUCCESS) s.nonlinear_convergence_failures = v;
  if (LS) {
    if (CVodeGetNumJacEvals(m, &v) == CV_SUCCESS) s.jac_evals = v;
    if (CVodeGetNumLinSolvSetups(m, &v) == CV_SUCCESS) s.linear_solver_setups = v;
    if (CVodeGetNumLinRhsEvals(m, &v) == CV_SUCCESS) s.rhs_evals_for_jacobian = v;
  }
  if (CVodeGetNumStabLimOrderReds(m, &v) == CV_SUCCESS) s.stability_order_reductions = v;
  realtype h = 0.0;
  if (CVodeGetLastStep(m, &h) == CV_SUCCESS) s.last_step = h;
  int q = 0;
  if (CVodeGetLastOrder(m, &q) == CV_SUCCESS) s.last_order = q;
  return s;
}

CvodeIntegrator::CvodeIntegrator(std::shared_ptr<OdeSystem> system, double t0,
                                 const Eigen::Ref<const Eigen::VectorXd>& x0, const IntegratorOptions& options)
    : Integrator(t0, x0, options.max_steps), impl_(std::make_unique<Impl>()) {
  const int n = sundials::checked_size("CvodeIntegrator", system.get());
  check_point("CvodeIntegrator", t0, x0, n);
  options.validate(n);
  if (options.method != Method::Bdf && options.method != Method::Adams)
    throw std::invalid_argument("CvodeIntegrator: method = " + to_string(options.method) +
                                " is not a CVODE method (bdf or adams); use make_integrator");
  const bool bdf = options.method == Method::Bdf;
  impl_->method = options.method;

  Impl& d = *impl_;
  d.initial_step = options.initial_step;
  d.cb.system = std::move(system);
  d.cb.n = n;

  d.ctx = sundials::make_context("CvodeIntegrator");
  SUNContext ctx = d.ctx.get();
  d.y = sundials::new_vector(n, ctx);
  sundials::view(d.y.get()) = x0;
  d.mem.reset(CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx));
  if (!d.mem) throw std::bad_alloc();
  void* mem = d.mem.get();

  // Route CVODE's messages to us before anything can fail.
  d.check("CVodeSetErrHandlerFn", CVodeSetErrHandlerFn(mem, &sundials::Callbacks::error_handler, &d.cb));
  d.check("CVodeInit", CVodeInit(mem, &sundials::Callbacks::rhs, t0, d.y.get()));
  d.check("CVodeSetUserData", CVodeSetUserData(mem, &d.cb));
  if (options.atol_vector.size() == 0) {
    d.check("CVodeSStolerances", CVodeSStolerances(mem, options.rtol, options.atol));
  } else {
    d.abstol = sundials::new_vector(n, ctx);
    sundials::view(d.abstol.get()) = options.atol_vector;
    d.check("CVodeSVtolerances", CVodeSVtolerances(mem, options.rtol, d.abstol.get()));
  }
  if (bdf) {
    d.A = sundials::new_dense_matrix(n, ctx);
    if (options.linear_solver == LinearSolver::EigenDense) {
      d.LS = sundials::eigen_lu_solver(n, ctx);
    } else {
      d.LS.reset(SUNLinSol_Dense(d.y.get(), d.A.get(), ctx));
      if (!d.LS) throw std::bad_alloc();
    }
    d.check("CVodeSetLinearSolver", CVodeSetLinearSolver(mem, d.LS.get(), d.A.get()));
    if (d.cb.system->has_jacobian()) d.check("CVodeSetJacFn", CVodeSetJacFn(mem, &sundials::Callbacks::jacobian));
    if (options.stability_limit_detection) d.check("CVodeSetStabLimDet", CVodeSetStabLimDet(mem, SUNTRUE));
  } else {
    // Adams for non-stiff problems: fixed-point (functional) iteration, no Jacobian.
    d.NLS.reset(SUNNonlinSol_FixedPoint(d.y.get(), 0, ctx));
    if (!d.NLS) throw std::bad_alloc();
    d.NLS->ops->solve = &fixed_point_solve;  // each solver has its own ops table
    d.check("CVodeSetNonlinearSolver", CVodeSetNonlinearSolver(mem, d.NLS.get()));
  }
  d.check("CVodeSetMaxNumSteps", CVodeSetMaxNumSteps(mem, options.max_steps));
  if (options.max_step > 0.0) d.check("CVodeSetMaxStep", CVodeSetMaxStep(mem, options.max_step));
  if (options.initial_step > 0.0) d.check("CVodeSetInitStep", CVodeSetInitStep(mem, options.initial_step));
  d.check("CVodeSetMaxOrd", CVodeSetMaxOrd(mem, options.max_order > 0 ? options.max_order : (bdf ? 5 : 12)));
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::reinit(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0, double initial_step) {
  Impl& d = *impl_;
  check_point("CvodeIntegrator::reinit", t0, x0, d.cb.n);
  sundials::check_initial_step("CvodeIntegrator::reinit", initial_step);
  add_counts(d.base, d.current_counts());  // CVodeReInit zeroes CVODE's counters; keep the totals
  sundials::view(d.y.get()) = x0;
  d.cb.clear();
  d.cb.stall_failures = 0;
  d.cb.stall_message.clear();
  d.check("CVodeReInit", CVodeReInit(d.mem.get(), t0, d.y.get()));
  // CVodeReInit keeps the optional inputs, so an initial step set here stays until reset.
  const double h0 = initial_step > 0.0 ? initial_step : d.initial_step;
  d.check("CVodeSetInitStep", CVodeSetInitStep(d.mem.get(), h0));
  t_ = t0;
  x_ = x0;
}

const Eigen::VectorXd& CvodeIntegrator::advance_to(double t_out, bool stop) {
  check_advance(t_out);
  if (t_out == t_) return x_;
  Impl& d = *impl_;
  d.cb.clear();
  if (stop)
    d.check("CVodeSetStopTime", CVodeSetStopTime(d.mem.get(), t_out));
  else if (d.stop_set)
    d.clear_stop();   // left by step_toward (one-step mode)
  struct ClearStop {  // also when the interrupt check throws
    Impl& d;
    bool stop;
    ~ClearStop() {
      if (stop) d.clear_stop();
    }
  } clear_stop{d, stop};
  const int flag = sundials::evolve_in_calls(
      max_steps_, poll_steps(), CV_TOO_MUCH_WORK, [&](long m) { CVodeSetMaxNumSteps(d.mem.get(), m); },
      [&] {
        realtype tret = t_;
        d.cb.clear();
        const int f = CVode(d.mem.get(), t_out, d.y.get(), &tret, CV_NORMAL);
        t_ = tret;
        x_ = sundials::view(d.y.get());
        return f;
      },
      [&] { poll_interrupt(); });
  if (flag < 0) d.fail("CVode", flag);
  return x_;
}

void CvodeIntegrator::step_toward(double t_final) {
  Impl& d = *impl_;
  d.check("CVodeSetStopTime", CVodeSetStopTime(d.mem.get(), t_final));
  d.stop_set = true;
  realtype tret = t_;
  d.cb.clear();
  const int flag = CVode(d.mem.get(), t_final, d.y.get(), &tret, CV_ONE_STEP);
  t_ = tret;
  x_ = sundials::view(d.y.get());
  if (flag < 0) d.fail("CVode", flag);
}

void CvodeIntegrator::too_much_work(double t_final) {
  // CVODE counts mxstep per call, and a one-step call takes one step: counted by solve_steps.
  impl_->cb.too_much_work(kCvode, "CVode", CV_TOO_MUCH_WORK, t_, t_final, max_steps_);
}

IntegratorCapabilities CvodeIntegrator::capabilities() const { return simmodheli::capabilities(impl_->method); }

const std::vector<std::string>& CvodeIntegrator::warnings() const { return impl_->cb.warnings; }

IntegratorStats CvodeIntegrator::stats() const {
  IntegratorStats s = impl_->current_counts();
  add_counts(s, impl_->base);
  return s;
}

}  // namespace simmodheli
