#include "simmodheli/simulation/integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>
#include <sstream>

#include "simmodheli/errors.hpp"

namespace simmodheli {

namespace {

// RAII owners of the SUNDIALS handles. Impl declares the context first, so that it
// is destroyed last (members are destroyed in reverse order of declaration).
struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(_generic_SUNLinearSolver* ls) const { SUNLinSolFree(ls); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
  std::string out = name ? name : "UNKNOWN";
  std::free(name);
  return out;
}

// A SUNLinearSolver (direct type) on Eigen's partial-pivoting LU: for CVODE's small dense
// Newton matrices it is several times faster than SUNDIALS' reference dense LU. The LU
// storage is allocated once; setup and solve allocate nothing.
struct EigenLuContent {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::VectorXd work;  // the permuted right-hand side (allocated once)
  sunindextype last_flag = 0;
};

int eigen_lu_setup(SUNLinearSolver S, SUNMatrix A) {
  auto* c = static_cast<EigenLuContent*>(S->content);
  const sunindextype n = SM_COLUMNS_D(A);
  c->lu.compute(Eigen::Map<const Eigen::MatrixXd>(SM_DATA_D(A), n, n));
  // Check the pivots in place (a temporary vector here would allocate at every setup).
  const Eigen::MatrixXd& lu = c->lu.matrixLU();
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(std::abs(lu(i, i)) > 0.0)) {
      c->last_flag = i + 1;
      return SUNLS_LUFACT_FAIL;  // recoverable: CVODE retries with a smaller step
    }
  c->last_flag = 0;
  return SUNLS_SUCCESS;
}

int eigen_lu_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype) {
  // P A = L U: x = U^-1 L^-1 P b, by column-oriented substitution on the stored factors
  // (contiguous inner loops; for these small systems several times faster than Eigen's
  // general blocked triangular solver). No allocation.
  auto* c = static_cast<EigenLuContent*>(S->content);
  const Eigen::Index n = SM_COLUMNS_D(A);
  const double* bd = N_VGetArrayPointer(b);
  double* w = c->work.data();
  const auto& perm = c->lu.permutationP().indices();
  for (Eigen::Index i = 0; i < n; ++i) w[perm[i]] = bd[i];
  const double* lu = c->lu.matrixLU().data();  // column-major, leading dimension n
  for (Eigen::Index j = 0; j < n; ++j) {  // L (unit diagonal)
    const double wj = w[j];
    const double* col = lu + j * n;
    for (Eigen::Index i = j + 1; i < n; ++i) w[i] -= col[i] * wj;
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {  // U
    const double* col = lu + j * n;
    const double wj = (w[j] /= col[j]);
    for (Eigen::Index i = 0; i < j; ++i) w[i] -= col[i] * wj;
  }
  double* xd = N_VGetArrayPointer(x);
  for (Eigen::Index i = 0; i < n; ++i) xd[i] = w[i];
  return SUNLS_SUCCESS;
}

SUNLinearSolver eigen_lu_solver(int n, SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
  S->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
  S->ops->initialize = [](SUNLinearSolver) { return SUNLS_SUCCESS; };
  S->ops->setup = &eigen_lu_setup;
  S->ops->solve = &eigen_lu_solve;
  S->ops->lastflag = [](SUNLinearSolver s) { return static_cast<EigenLuContent*>(s->content)->last_flag; };
  S->ops->free = [](SUNLinearSolver s) {
    if (!s) return SUNLS_SUCCESS;
    delete static_cast<EigenLuContent*>(s->content);
    s->content = nullptr;
    SUNLinSolFreeEmpty(s);
    return SUNLS_SUCCESS;
  };
  try {
    auto* c = new EigenLuContent();
    c->lu = Eigen::PartialPivLU<Eigen::MatrixXd>(n);
    c->work.resize(n);
    S->content = c;
  } catch (...) {
    SUNLinSolFreeEmpty(S);
    return nullptr;
  }
  return S;
}

// ---------------------------------------------------------------------------------------
// Vector and matrix kernels. The vectors are SUNDIALS serial vectors (N_VNew_Serial: the
// same content layout, so N_VGetArrayPointer, the NV_*_S macros and the dense linear
// solvers work on them unchanged), with the operations CVODE uses replaced by these
// loops, compiled with the library's own flags; with the fused and vector-array
// operations enabled, CVODE makes one call where it would otherwise loop over vectors.
// (The distribution's SUNDIALS libraries may be built without optimisation, which makes
// their kernels the largest cost of a step for these small systems.) Each kernel computes
// what the serial one does, element by element in the same order and with the same
// rounding (reductions sum in index order), so the results do not change. The dense
// matrices get the same treatment for the copy, scale-and-add-identity and zeroing that
// CVODE's linear-solver interface does at every setup.
namespace fast {

inline double* data(N_Vector v) { return NV_DATA_S(v); }
inline sunindextype length(N_Vector v) { return NV_LENGTH_S(v); }

void linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  const sunindextype n = length(z);
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
  } else if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
  } else if (a == -1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = yd[i] - xd[i];
  } else if (b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + yd[i];
  } else if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b * yd[i];
  } else if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
  } else if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
}
void constant(realtype c, N_Vector z) {
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = c;
}
void prod(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] * yd[i];
}
void div(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] / yd[i];
}
void scale(realtype c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  const sunindextype n = length(z);
  if (c == 1.0) {
    if (xd != zd)
      for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i];
  } else if (c == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}
void abs_(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = std::abs(xd[i]);
}
void inv(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = 1.0 / xd[i];
}
void add_const(N_Vector x, realtype b, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] + b;
}
realtype dot(N_Vector x, N_Vector y) {
  const double *xd = data(x), *yd = data(y);
  double s = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) s += xd[i] * yd[i];
  return s;
}
realtype max_norm(N_Vector x) {
  const double* xd = data(x);
  double m = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i)
    if (std::abs(xd[i]) > m) m = std::abs(xd[i]);
  return m;
}
inline double wsqrsum(const double* xd, const double* wd, sunindextype n) {
  double s = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const double p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}
realtype wrms_norm(N_Vector x, N_Vector w) {
  const sunindextype n = length(x);
  return std::sqrt(wsqrsum(data(x), data(w), n) / static_cast<double>(n));
}
realtype min_(N_Vector x) {
  const double* xd = data(x);
  double m = xd[0];
  for (sunindextype i = 1, n = length(x); i < n; ++i)
    if (xd[i] < m) m = xd[i];
  return m;
}
void compare(realtype c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = std::abs(xd[i]) >= c ? 1.0 : 0.0;
}
booleantype inv_test(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  booleantype ok = SUNTRUE;
  for (sunindextype i = 0, n = length(z); i < n; ++i) {
    if (xd[i] == 0.0) ok = SUNFALSE;
    else zd[i] = 1.0 / xd[i];
  }
  return ok;
}

// Fused operations. Each output element is computed from the inputs' elements before it
// is written, so an output may alias any input.
int linear_combination(int nvec, realtype* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  double* zd = data(z);
  const sunindextype n = length(z);
  if (nvec == 1) {
    scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    linear_sum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  constexpr int kMax = 8;  // CVODE combines at most q + 1 <= 6 vectors here
  if (nvec <= kMax) {
    const double* xs[kMax];
    for (int k = 0; k < nvec; ++k) xs[k] = data(X[k]);
    for (sunindextype i = 0; i < n; ++i) {
      double s = c[0] * xs[0][i];
      for (int k = 1; k < nvec; ++k) s += c[k] * xs[k][i];
      zd[i] = s;
    }
    return 0;
  }
  for (sunindextype i = 0; i < n; ++i) {
    double s = c[0] * data(X[0])[i];
    for (int k = 1; k < nvec; ++k) s += c[k] * data(X[k])[i];
    zd[i] = s;
  }
  return 0;
}
int scale_add_multi(int nvec, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  const double* xd = data(x);
  const sunindextype n = length(x);
  for (int k = 0; k < nvec; ++k) {
    const double* yd = data(Y[k]);
    double* zd = data(Z[k]);
    const double ak = a[k];
    for (sunindextype i = 0; i < n; ++i) zd[i] = ak * xd[i] + yd[i];
  }
  return 0;
}
int dot_prod_multi(int nvec, N_Vector x, N_Vector* Y, realtype* d) {
  if (nvec < 1) return -1;
  for (int k = 0; k < nvec; ++k) d[k] = dot(x, Y[k]);
  return 0;
}
int linear_sum_array(int nvec, realtype a, N_Vector* X, realtype b, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int k = 0; k < nvec; ++k) linear_sum(a, X[k], b, Y[k], Z[k]);
  return 0;
}
int scale_array(int nvec, realtype* c, N_Vector* X, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int k = 0; k < nvec; ++k) scale(c[k], X[k], Z[k]);
  return 0;
}
int const_array(int nvec, realtype c, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int k = 0; k < nvec; ++k) constant(c, Z[k]);
  return 0;
}
int wrms_norm_array(int nvec, N_Vector* X, N_Vector* W, realtype* nrm) {
  if (nvec < 1) return -1;
  for (int k = 0; k < nvec; ++k) nrm[k] = wrms_norm(X[k], W[k]);
  return 0;
}
int scale_add_multi_array(int nvec, int nsum, realtype* a, N_Vector* X, N_Vector** Y, N_Vector** Z) {
  if (nvec < 1 || nsum < 1) return -1;
  for (int i = 0; i < nvec; ++i) {
    const double* xd = data(X[i]);
    const sunindextype n = length(X[i]);
    for (int j = 0; j < nsum; ++j) {
      const double* yd = data(Y[j][i]);
      double* zd = data(Z[j][i]);
      for (sunindextype e = 0; e < n; ++e) zd[e] = a[j] * xd[e] + yd[e];
    }
  }
  return 0;
}
int linear_combination_array(int nvec, int nsum, realtype* c, N_Vector** X, N_Vector* Z) {
  if (nvec < 1 || nsum < 1) return -1;
  for (int i = 0; i < nvec; ++i) {
    double* zd = data(Z[i]);
    const sunindextype n = length(Z[i]);
    for (sunindextype e = 0; e < n; ++e) {
      double s = c[0] * data(X[0][i])[e];
      for (int j = 1; j < nsum; ++j) s += c[j] * data(X[j][i])[e];
      zd[e] = s;
    }
  }
  return 0;
}

/// Installs the kernels in a serial vector; its clones copy them (N_VCloneEmpty copies the
/// operations table).
void install(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = &linear_sum;
  o->nvconst = &constant;
  o->nvprod = &prod;
  o->nvdiv = &div;
  o->nvscale = &scale;
  o->nvabs = &abs_;
  o->nvinv = &inv;
  o->nvaddconst = &add_const;
  o->nvdotprod = &dot;
  o->nvmaxnorm = &max_norm;
  o->nvwrmsnorm = &wrms_norm;
  o->nvmin = &min_;
  o->nvcompare = &compare;
  o->nvinvtest = &inv_test;
  o->nvlinearcombination = &linear_combination;
  o->nvscaleaddmulti = &scale_add_multi;
  o->nvdotprodmulti = &dot_prod_multi;
  o->nvlinearsumvectorarray = &linear_sum_array;
  o->nvscalevectorarray = &scale_array;
  o->nvconstvectorarray = &const_array;
  o->nvwrmsnormvectorarray = &wrms_norm_array;
  o->nvscaleaddmultivectorarray = &scale_add_multi_array;
  o->nvlinearcombinationvectorarray = &linear_combination_array;
  // The masked variant keeps the serial implementation (CVODE uses it only with
  // inequality constraints or in its quadrature/sensitivity modules).
  o->nvwrmsnormmaskvectorarray = nullptr;
}

/// A serial vector of length n with the kernels installed (nullptr if out of memory).
N_Vector new_vector(sunindextype n, SUNContext ctx) {
  N_Vector v = N_VNew_Serial(n, ctx);
  if (v) install(v);
  return v;
}

// Dense matrices (SUNDenseMatrix layout): column-major data of rows * columns.
int mat_zero(SUNMatrix A) {
  double* d = SM_DATA_D(A);
  for (sunindextype i = 0, n = SM_LDATA_D(A); i < n; ++i) d[i] = 0.0;
  return SUNMAT_SUCCESS;
}
int mat_copy(SUNMatrix A, SUNMatrix B) {  // B = A
  if (SM_ROWS_D(A) != SM_ROWS_D(B) || SM_COLUMNS_D(A) != SM_COLUMNS_D(B)) return SUNMAT_ILL_INPUT;
  const double* a = SM_DATA_D(A);
  double* b = SM_DATA_D(B);
  for (sunindextype i = 0, n = SM_LDATA_D(A); i < n; ++i) b[i] = a[i];
  return SUNMAT_SUCCESS;
}
int mat_scale_add_identity(realtype c, SUNMatrix A) {  // A = c A + I
  double* d = SM_DATA_D(A);
  const sunindextype m = SM_ROWS_D(A), n = SM_COLUMNS_D(A);
  for (sunindextype j = 0; j < n; ++j) {
    double* col = d + j * m;
    for (sunindextype i = 0; i < m; ++i) col[i] *= c;
    if (j < m) col[j] += 1.0;
  }
  return SUNMAT_SUCCESS;
}
void install(SUNMatrix A);
SUNMatrix mat_clone(SUNMatrix A) {
  SUNMatrix B = SUNDenseMatrix(SM_ROWS_D(A), SM_COLUMNS_D(A), A->sunctx);
  if (B) install(B);
  return B;
}
void install(SUNMatrix A) {
  A->ops->zero = &mat_zero;
  A->ops->copy = &mat_copy;
  A->ops->scaleaddi = &mat_scale_add_identity;
  A->ops->clone = &mat_clone;  // CVODE's saved Jacobian is a clone: it gets the kernels too
}

/// A dense n x n matrix with the kernels installed (nullptr if out of memory).
SUNMatrix new_matrix(sunindextype n, SUNContext ctx) {
  SUNMatrix A = SUNDenseMatrix(n, n, ctx);
  if (A) install(A);
  return A;
}

}  // namespace fast

}  // namespace

FunctionOdeSystem::FunctionOdeSystem(int n, Rhs rhs, Jacobian jac)
    : n_(n), rhs_(std::move(rhs)), jac_(std::move(jac)) {
  if (n <= 0) throw std::invalid_argument("FunctionOdeSystem: n must be positive, got " + std::to_string(n));
  if (!rhs_) throw std::invalid_argument("FunctionOdeSystem: the right-hand side is empty");
}

void IntegratorOptions::validate(int n) const {
  auto bad = [](const char* name, double v, const char* rule) {
    std::ostringstream os;
    os << "IntegratorOptions." << name << " = " << v << " is invalid: " << rule;
    throw std::invalid_argument(os.str());
  };
  if (!(rtol > 0.0) || !std::isfinite(rtol)) bad("rtol", rtol, "must be positive and finite");
  if (rtol < 1e-15) bad("rtol", rtol, "must be at least 1e-15");
  if (atol_vector.size() == 0) {
    if (!(atol > 0.0) || !std::isfinite(atol)) bad("atol", atol, "must be positive and finite");
  } else {
    check_size("IntegratorOptions.atol_vector size", n, atol_vector.size());
    for (int i = 0; i < n; ++i)
      if (!(atol_vector[i] > 0.0) || !std::isfinite(atol_vector[i]))
        bad(("atol_vector[" + std::to_string(i) + "]").c_str(), atol_vector[i],
            "must be positive and finite");
  }
  if (max_steps <= 0) bad("max_steps", static_cast<double>(max_steps), "must be positive");
  if (!(max_step >= 0.0)) bad("max_step", max_step, "must be >= 0 (0 means unbounded)");
  if (!(initial_step >= 0.0)) bad("initial_step", initial_step, "must be >= 0 (0 means automatic)");
  if (max_order < 1 || max_order > 5) bad("max_order", max_order, "BDF order must be 1..5");
}

struct CvodeIntegrator::Impl {
  // Declaration order matters: the context first, destroyed last.
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> ctx;
  std::unique_ptr<_generic_N_Vector, VectorDeleter> y;
  std::unique_ptr<_generic_N_Vector, VectorDeleter> abstol;
  std::unique_ptr<_generic_SUNMatrix, MatrixDeleter> A;
  std::unique_ptr<_generic_SUNLinearSolver, LinearSolverDeleter> LS;
  std::unique_ptr<void, CvodeDeleter> mem;

  std::shared_ptr<OdeSystem> system;
  int n = 0;
  double t = 0.0;
  Eigen::VectorXd x;

  // What went wrong inside a callback, rethrown after CVode returns.
  std::exception_ptr callback_exception;
  std::string callback_message;
  double callback_t = 0.0;  // the time the failing callback was called at
  // CVODE's own error messages (from its error handler instead of stderr).
  std::string last_error;
  std::vector<std::string> warnings;
  IntegratorStats base;  // counters accumulated before the last reinit
  double initial_step = 0.0;  // the option, restored at reinit
  long max_steps = 0;    // per output interval (CVODE's mxstep); enforced by hand in one-step mode

  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* user_data) noexcept;
  static int jac(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user_data, N_Vector,
                 N_Vector, N_Vector) noexcept;
  static void error_handler(int code, const char* module, const char* function, char* msg,
                            void* user_data) noexcept;

  IntegratorStats current_counts() const;
  [[noreturn]] void fail(const char* function, int flag);
  void check(const char* function, int flag) {
    if (flag < 0) fail(function, flag);
  }
};

int CvodeIntegrator::Impl::rhs(realtype t, N_Vector y, N_Vector ydot, void* user_data) noexcept {
  auto* self = static_cast<Impl*>(user_data);
  try {
    Eigen::Map<const Eigen::VectorXd> xv(N_VGetArrayPointer(y), self->n);
    Eigen::Map<Eigen::VectorXd> dv(N_VGetArrayPointer(ydot), self->n);
    self->system->rhs(t, xv, dv);
    for (int i = 0; i < self->n; ++i) {
      if (!std::isfinite(dv[i])) {
        std::ostringstream os;
        os << "right-hand side returned a non-finite value (" << dv[i] << ") in component " << i
           << " at t = " << t;
        self->callback_message = os.str();
        return 1;  // recoverable: CVODE retries with a smaller step, then gives up
      }
    }
    return 0;
  } catch (const RecoverableError& e) {
    self->callback_message = e.what();
    return 1;
  } catch (const std::exception& e) {
    self->callback_exception = std::current_exception();
    self->callback_message = e.what();
    self->callback_t = t;
    return -1;
  } catch (...) {
    self->callback_exception = std::current_exception();
    self->callback_message = "unknown exception in the right-hand side";
    self->callback_t = t;
    return -1;
  }
}

int CvodeIntegrator::Impl::jac(realtype t, N_Vector y, N_Vector, SUNMatrix J, void* user_data,
                               N_Vector, N_Vector, N_Vector) noexcept {
  auto* self = static_cast<Impl*>(user_data);
  try {
    Eigen::Map<const Eigen::VectorXd> xv(N_VGetArrayPointer(y), self->n);
    // SUNDIALS dense matrices are column-major, like Eigen's default.
    Eigen::Map<Eigen::MatrixXd> Jm(SM_DATA_D(J), self->n, self->n);
    Jm.setZero();
    self->system->jacobian(t, xv, Jm);
    return 0;
  } catch (const RecoverableError& e) {
    self->callback_message = e.what();
    return 1;
  } catch (const std::exception& e) {
    self->callback_exception = std::current_exception();
    self->callback_message = std::string("Jacobian: ") + e.what();
    self->callback_t = t;
    return -1;
  } catch (...) {
    self->callback_exception = std::current_exception();
    self->callback_message = "unknown exception in the Jacobian";
    self->callback_t = t;
    return -1;
  }
}

void CvodeIntegrator::Impl::error_handler(int code, const char* module, const char* function,
                                          char* msg, void* user_data) noexcept {
  auto* self = static_cast<Impl*>(user_data);
  try {
    std::string text = std::string(module ? module : "CVODE") + "/" + (function ? function : "?") +
                       ": " + (msg ? msg : "");
    if (code == CV_WARNING)
      self->warnings.push_back(std::move(text));
    else
      self->last_error = std::move(text);
  } catch (...) {
    // Out of memory while storing a message: nothing sensible to do in a C callback.
  }
}

IntegratorStats CvodeIntegrator::Impl::current_counts() const {
  IntegratorStats s;
  void* m = mem.get();
  long v = 0;
  if (CVodeGetNumSteps(m, &v) == CV_SUCCESS) s.steps = v;
  if (CVodeGetNumRhsEvals(m, &v) == CV_SUCCESS) s.rhs_evals = v;
  if (CVodeGetNumJacEvals(m, &v) == CV_SUCCESS) s.jac_evals = v;
  if (CVodeGetNumErrTestFails(m, &v) == CV_SUCCESS) s.error_test_failures = v;
  if (CVodeGetNumNonlinSolvIters(m, &v) == CV_SUCCESS) s.nonlinear_iterations = v;
  if (CVodeGetNumNonlinSolvConvFails(m, &v) == CV_SUCCESS) s.nonlinear_convergence_failures = v;
  if (CVodeGetNumLinSolvSetups(m, &v) == CV_SUCCESS) s.linear_solver_setups = v;
  if (CVodeGetNumLinRhsEvals(m, &v) == CV_SUCCESS) s.rhs_evals_for_jacobian = v;
  realtype h = 0.0;
  if (CVodeGetLastStep(m, &h) == CV_SUCCESS) s.last_step = h;
  int q = 0;
  if (CVodeGetLastOrder(m, &q) == CV_SUCCESS) s.last_order = q;
  return s;
}

void CvodeIntegrator::Impl::fail(const char* function, int flag) {
  realtype tcur = t;
  if (mem) CVodeGetCurrentTime(mem.get(), &tcur);
  // A callback that threw: report the time it was called at (CVODE's current time is
  // its last good step, before the trial step that called it).
  if (callback_exception) tcur = callback_t;
  std::string message = last_error.empty() ? std::string("(no message from CVODE)") : last_error;
  std::string cause = callback_message;
  std::exception_ptr inner = callback_exception;
  callback_exception = nullptr;
  callback_message.clear();
  last_error.clear();
  SolverError err("CVODE", function, flag, flag_name(flag), tcur, message, cause);
  if (inner) {
    // Keep the user's exception reachable as the nested exception.
    try {
      std::rethrow_exception(inner);
    } catch (...) {
      std::throw_with_nested(err);
    }
  }
  throw err;
}

CvodeIntegrator::CvodeIntegrator(std::shared_ptr<OdeSystem> system, double t0,
                                 const Eigen::Ref<const Eigen::VectorXd>& x0,
                                 const IntegratorOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!system) throw std::invalid_argument("CvodeIntegrator: system is null");
  const int n = system->size();
  if (n <= 0) throw std::invalid_argument("CvodeIntegrator: system size must be positive, got " + std::to_string(n));
  check_size("CvodeIntegrator: initial state size", n, x0.size());
  if (!std::isfinite(t0)) throw std::invalid_argument("CvodeIntegrator: t0 is not finite");
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x0[i]))
      throw std::invalid_argument("CvodeIntegrator: initial state component " + std::to_string(i) +
                                  " is not finite");
  options.validate(n);

  Impl& d = *impl_;
  d.max_steps = options.max_steps;
  d.initial_step = options.initial_step;
  d.system = std::move(system);
  d.n = n;
  d.t = t0;
  d.x = x0;

  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || !ctx)
    throw std::runtime_error("CvodeIntegrator: SUNContext_Create failed");
  d.ctx.reset(ctx);
  d.y.reset(fast::new_vector(n, ctx));
  if (!d.y) throw std::bad_alloc();
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(d.y.get()), n) = x0;
  d.A.reset(fast::new_matrix(n, ctx));
  if (!d.A) throw std::bad_alloc();
  d.LS.reset(options.linear_solver == LinearSolver::EigenDense ? eigen_lu_solver(n, ctx)
                                                               : SUNLinSol_Dense(d.y.get(), d.A.get(), ctx));
  if (!d.LS) throw std::bad_alloc();
  d.mem.reset(CVodeCreate(CV_BDF, ctx));
  if (!d.mem) throw std::bad_alloc();
  void* mem = d.mem.get();

  // Route CVODE's messages to us before anything can fail.
  d.check("CVodeSetErrHandlerFn", CVodeSetErrHandlerFn(mem, &Impl::error_handler, &d));
  d.check("CVodeInit", CVodeInit(mem, &Impl::rhs, t0, d.y.get()));
  d.check("CVodeSetUserData", CVodeSetUserData(mem, &d));
  if (options.atol_vector.size() == 0) {
    d.check("CVodeSStolerances", CVodeSStolerances(mem, options.rtol, options.atol));
  } else {
    d.abstol.reset(fast::new_vector(n, ctx));
    if (!d.abstol) throw std::bad_alloc();
    Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(d.abstol.get()), n) = options.atol_vector;
    d.check("CVodeSVtolerances", CVodeSVtolerances(mem, options.rtol, d.abstol.get()));
  }
  d.check("CVodeSetLinearSolver", CVodeSetLinearSolver(mem, d.LS.get(), d.A.get()));
  if (d.system->has_jacobian()) d.check("CVodeSetJacFn", CVodeSetJacFn(mem, &Impl::jac));
  d.check("CVodeSetMaxNumSteps", CVodeSetMaxNumSteps(mem, options.max_steps));
  if (options.max_step > 0.0) d.check("CVodeSetMaxStep", CVodeSetMaxStep(mem, options.max_step));
  if (options.initial_step > 0.0)
    d.check("CVodeSetInitStep", CVodeSetInitStep(mem, options.initial_step));
  d.check("CVodeSetMaxOrd", CVodeSetMaxOrd(mem, options.max_order));
}

CvodeIntegrator::~CvodeIntegrator() = default;
CvodeIntegrator::CvodeIntegrator(CvodeIntegrator&&) noexcept = default;
CvodeIntegrator& CvodeIntegrator::operator=(CvodeIntegrator&&) noexcept = default;

void CvodeIntegrator::reinit(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0, double initial_step) {
  Impl& d = *impl_;
  check_size("CvodeIntegrator::reinit: state size", d.n, x0.size());
  if (!std::isfinite(t0)) throw std::invalid_argument("CvodeIntegrator::reinit: t0 is not finite");
  for (int i = 0; i < d.n; ++i)
    if (!std::isfinite(x0[i]))
      throw std::invalid_argument("CvodeIntegrator::reinit: state component " + std::to_string(i) +
                                  " is not finite");
  // CVodeReInit zeroes CVODE's counters; keep the totals.
  IntegratorStats now = d.current_counts();
  d.base.steps += now.steps;
  d.base.rhs_evals += now.rhs_evals;
  d.base.jac_evals += now.jac_evals;
  d.base.error_test_failures += now.error_test_failures;
  d.base.nonlinear_iterations += now.nonlinear_iterations;
  d.base.nonlinear_convergence_failures += now.nonlinear_convergence_failures;
  d.base.linear_solver_setups += now.linear_solver_setups;
  d.base.rhs_evals_for_jacobian += now.rhs_evals_for_jacobian;
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(d.y.get()), d.n) = x0;
  if (!std::isfinite(initial_step) || initial_step < 0.0) {
    std::ostringstream os;
    os << "CvodeIntegrator::reinit: initial_step = " << initial_step << " must be finite and >= 0";
    throw std::invalid_argument(os.str());
  }
  d.check("CVodeReInit", CVodeReInit(d.mem.get(), t0, d.y.get()));
  // CVodeReInit keeps the optional inputs, so an initial step set here stays until reset.
  const double h0 = initial_step > 0.0 ? initial_step : d.initial_step;
  d.check("CVodeSetInitStep", CVodeSetInitStep(d.mem.get(), h0));
  d.t = t0;
  d.x = x0;
}

const Eigen::VectorXd& CvodeIntegrator::advance_to(double t_out, bool stop) {
  Impl& d = *impl_;
  if (!std::isfinite(t_out)) throw std::invalid_argument("CvodeIntegrator::advance_to: t_out is not finite");
  if (t_out < d.t) {
    std::ostringstream os;
    os.precision(17);
    os << "CvodeIntegrator::advance_to: t_out = " << t_out << " is before the current time " << d.t;
    throw std::invalid_argument(os.str());
  }
  if (t_out == d.t) return d.x;
  realtype tret = d.t;
  d.callback_exception = nullptr;
  d.callback_message.clear();
  d.last_error.clear();
  if (stop) d.check("CVodeSetStopTime", CVodeSetStopTime(d.mem.get(), t_out));
  const int flag = CVode(d.mem.get(), t_out, d.y.get(), &tret, CV_NORMAL);
  // SUNDIALS 6.4 has no CVodeClearStopTime; a stop time at infinity disables it.
  if (stop) CVodeSetStopTime(d.mem.get(), std::numeric_limits<double>::max());
  if (flag < 0) {
    d.t = tret;
    d.x = Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(d.y.get()), d.n);
    d.fail("CVode", flag);
  }
  d.t = tret;
  d.x = Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(d.y.get()), d.n);
  return d.x;
}

Solution CvodeIntegrator::solve(const Eigen::Ref<const Eigen::VectorXd>& t_eval,
                                bool raise_on_failure) {
  Impl& d = *impl_;
  const Eigen::Index m = t_eval.size();
  for (Eigen::Index k = 0; k < m; ++k) {
    if (!std::isfinite(t_eval[k]))
      throw std::invalid_argument("CvodeIntegrator::solve: t_eval[" + std::to_string(k) + "] is not finite");
    if ((k == 0 && t_eval[k] < d.t) || (k > 0 && t_eval[k] < t_eval[k - 1])) {
      std::ostringstream os;
      os.precision(17);
      os << "CvodeIntegrator::solve: t_eval must be non-decreasing from the current time " << d.t
         << ", but t_eval[" << k << "] = " << t_eval[k];
      throw std::invalid_argument(os.str());
    }
  }
  Solution sol;
  sol.t = t_eval;
  sol.x.resize(d.n, m);
  sol.message = "The solver successfully reached the end of the integration interval.";
  for (Eigen::Index k = 0; k < m; ++k) {
    try {
      sol.x.col(k) = advance_to(t_eval[k]);
    } catch (const SolverError& e) {
      if (raise_on_failure) throw;
      sol.success = false;
      sol.message = e.what();
      sol.t.conservativeResize(k);
      sol.x.conservativeResize(d.n, k);
      break;
    }
  }
  sol.stats = stats();
  return sol;
}

Solution CvodeIntegrator::solve_steps(double t_final, bool raise_on_failure) {
  Impl& d = *impl_;
  if (!std::isfinite(t_final) || t_final < d.t) {
    std::ostringstream os;
    os.precision(17);
    os << "CvodeIntegrator::solve_steps: t_final = " << t_final << " must be finite and not before the current time "
       << d.t;
    throw std::invalid_argument(os.str());
  }
  // Flat, amortised storage: no allocation per step.
  std::vector<double> ts{d.t};
  std::vector<double> xs(d.x.data(), d.x.data() + d.n);
  Solution sol;
  sol.message = "The solver successfully reached the end of the integration interval.";
  if (t_final > d.t) {
    d.check("CVodeSetStopTime", CVodeSetStopTime(d.mem.get(), t_final));
    long taken = 0;
    while (d.t < t_final) {
      if (++taken > d.max_steps) {
        // CVODE counts mxstep per call, and a one-step call takes one step: count here.
        std::ostringstream os;
        os << "At t = " << d.t << ", mxstep steps taken before reaching t_final = " << t_final
           << " (max_steps = " << d.max_steps << ")";
        SolverError e("CVODE", "CVode", CV_TOO_MUCH_WORK, flag_name(CV_TOO_MUCH_WORK), d.t, os.str());
        if (raise_on_failure) {
          CVodeSetStopTime(d.mem.get(), std::numeric_limits<double>::max());
          throw e;
        }
        sol.success = false;
        sol.message = e.what();
        break;
      }
      realtype tret = d.t;
      d.callback_exception = nullptr;
      d.callback_message.clear();
      d.last_error.clear();
      const int flag = CVode(d.mem.get(), t_final, d.y.get(), &tret, CV_ONE_STEP);
      d.t = tret;
      d.x = Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(d.y.get()), d.n);
      if (flag < 0) {
        try {
          d.fail("CVode", flag);
        } catch (const SolverError& e) {
          if (raise_on_failure) throw;
          sol.success = false;
          sol.message = e.what();
          break;
        }
      }
      ts.push_back(d.t);
      xs.insert(xs.end(), d.x.data(), d.x.data() + d.n);
    }
    // SUNDIALS 6.4 has no CVodeClearStopTime: move the stop time out of the way.
    CVodeSetStopTime(d.mem.get(), std::numeric_limits<double>::max());
  }
  sol.t = Eigen::Map<const Eigen::VectorXd>(ts.data(), static_cast<Eigen::Index>(ts.size()));
  sol.x = Eigen::Map<const Eigen::MatrixXd>(xs.data(), d.n, static_cast<Eigen::Index>(ts.size()));
  sol.stats = stats();
  return sol;
}

double CvodeIntegrator::time() const { return impl_->t; }
const Eigen::VectorXd& CvodeIntegrator::state() const { return impl_->x; }
int CvodeIntegrator::size() const { return impl_->n; }
const std::vector<std::string>& CvodeIntegrator::warnings() const { return impl_->warnings; }

IntegratorStats CvodeIntegrator::stats() const {
  IntegratorStats s = impl_->current_counts();
  const IntegratorStats& b = impl_->base;
  s.steps += b.steps;
  s.rhs_evals += b.rhs_evals;
  s.jac_evals += b.jac_evals;
  s.error_test_failures += b.error_test_failures;
  s.nonlinear_iterations += b.nonlinear_iterations;
  s.nonlinear_convergence_failures += b.nonlinear_convergence_failures;
  s.linear_solver_setups += b.linear_solver_setups;
  s.rhs_evals_for_jacobian += b.rhs_evals_for_jacobian;
  return s;
}

}  // namespace simmodheli
