#include "sundials_support.hpp"

#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdlib>
#include <new>
#include <sstream>
#include <stdexcept>

#include "simmodheli/errors.hpp"

namespace simmodheli::sundials {

namespace {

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
  for (Eigen::Index j = 0; j < n; ++j) {       // L (unit diagonal)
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

SUNLinearSolver new_eigen_lu(int n, SUNContext ctx) {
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

}  // namespace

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
// CVODE's linear-solver interface does at every setup. ARKODE's explicit methods use the
// same vector operations (linear combinations of the stages, the WRMS norm).
namespace {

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
    if (xd[i] == 0.0)
      ok = SUNFALSE;
    else
      zd[i] = 1.0 / xd[i];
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

Context make_context(const char* who) {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || !ctx)
    throw std::runtime_error(std::string(who) + ": SUNContext_Create failed");
  return Context(ctx);
}

Vector new_vector(sunindextype n, SUNContext ctx) {
  Vector v(fast::new_vector(n, ctx));
  if (!v) throw std::bad_alloc();
  return v;
}

Matrix new_dense_matrix(sunindextype n, SUNContext ctx) {
  Matrix m(fast::new_matrix(n, ctx));
  if (!m) throw std::bad_alloc();
  return m;
}

LinearSolver eigen_lu_solver(int n, SUNContext ctx) {
  LinearSolver ls(new_eigen_lu(n, ctx));
  if (!ls) throw std::bad_alloc();
  return ls;
}

namespace {
/// Runs a callback's body for SUNDIALS, which must not see an exception: 0 or the body's
/// code; 1 (recoverable: the solver retries a smaller step) for a RecoverableError; -1
/// (fatal) for any other exception, kept with the time for the rethrow after the solver
/// returns. `prefix` starts the kept message ("Jacobian: "), `what` names the callback.
template <class Fn>
int guarded_call(Callbacks* self, realtype t, const char* what, const char* prefix, Fn&& fn) noexcept {
  try {
    const int code = fn();
    return code == 1 ? self->recoverable(t) : code;
  } catch (const RecoverableError& e) {
    self->message = e.what();
    return self->recoverable(t);
  } catch (const Interrupted& e) {
    self->exception = std::current_exception();
    self->message = e.what();
    self->exception_t = t;
    self->interrupted = true;
    return -1;
  } catch (const std::exception& e) {
    self->exception = std::current_exception();
    self->message = std::string(prefix) + e.what();
    self->exception_t = t;
    return -1;
  } catch (...) {
    self->exception = std::current_exception();
    self->message = std::string("unknown exception in the ") + what;
    self->exception_t = t;
    return -1;
  }
}

template <class Fn>
int guarded(Callbacks* self, realtype t, const char* what, const char* prefix, Fn&& fn) noexcept {
  // An interrupt is final: a solver that retries (CVODE's fixed-point iteration takes a
  // failed evaluation for a convergence failure) must not go on past it.
  if (self->interrupted) return -1;
  const int code = guarded_call(self, t, what, prefix, fn);
  if (code < 0) self->fatal = true;
  return code;
}

}  // namespace

int Callbacks::rhs(realtype t, N_Vector y, N_Vector ydot, void* user_data) noexcept {
  auto* self = static_cast<Callbacks*>(user_data);
  return guarded(self, t, "right-hand side", "", [&] {
    Eigen::Map<const Eigen::VectorXd> xv(N_VGetArrayPointer(y), self->n);
    Eigen::Map<Eigen::VectorXd> dv(N_VGetArrayPointer(ydot), self->n);
    self->system->rhs(t, xv, dv);
    for (int i = 0; i < self->n; ++i) {
      if (!std::isfinite(dv[i])) {
        std::ostringstream os;
        os << "right-hand side returned a non-finite value (" << dv[i] << ") in component " << i << " at t = " << t;
        self->message = os.str();
        return 1;  // recoverable: the solver retries with a smaller step, then gives up
      }
    }
    return 0;
  });
}

int Callbacks::jacobian(realtype t, N_Vector y, N_Vector, SUNMatrix J, void* user_data, N_Vector, N_Vector,
                        N_Vector) noexcept {
  auto* self = static_cast<Callbacks*>(user_data);
  return guarded(self, t, "Jacobian", "Jacobian: ", [&] {
    Eigen::Map<const Eigen::VectorXd> xv(N_VGetArrayPointer(y), self->n);
    // SUNDIALS dense matrices are column-major, like Eigen's default.
    Eigen::Map<Eigen::MatrixXd> Jm(SM_DATA_D(J), self->n, self->n);
    Jm.setZero();
    self->system->jacobian(t, xv, Jm);
    return 0;
  });
}

std::string SolverCalls::name_of(int flag) const {
  char* name = flag_name(flag);
  std::string out = name ? name : "UNKNOWN";
  std::free(name);
  return out;
}

void check_initial_step(const char* who, double h) {
  if (!std::isfinite(h) || h < 0.0) {
    std::ostringstream os;
    os << who << ": initial_step = " << h << " must be finite and >= 0";
    throw std::invalid_argument(os.str());
  }
}

int checked_size(const char* who, const OdeSystem* system) {
  if (!system) throw std::invalid_argument(std::string(who) + ": system is null");
  const int n = system->size();
  if (n <= 0)
    throw std::invalid_argument(std::string(who) + ": system size must be positive, got " + std::to_string(n));
  return n;
}

void Callbacks::too_much_work(const SolverCalls& api, const char* function, int flag, double t, double t_final,
                              long max_steps) const {
  std::ostringstream os;
  os << "At t = " << t << ", mxstep steps taken before reaching t_final = " << t_final << " (max_steps = " << max_steps
     << ")";
  throw SolverError(api.solver, function, flag, api.name_of(flag), t, os.str(), stall_message);
}

void Callbacks::fail(const SolverCalls& api, void* mem, const char* function, int flag) {
  realtype tcur = 0.0;
  if (mem) api.current_time(mem, &tcur);
  fail(api.solver, function, flag, api.name_of(flag), tcur);
}

void Callbacks::error_handler(int code, const char* module, const char* function, char* msg, void* user_data) noexcept {
  auto* self = static_cast<Callbacks*>(user_data);
  try {
    std::string text =
        std::string(module ? module : "SUNDIALS") + "/" + (function ? function : "?") + ": " + (msg ? msg : "");
    if (code == 99)  // CV_WARNING == ARK_WARNING
      self->warnings.push_back(std::move(text));
    else
      self->last_error = std::move(text);
  } catch (...) {
    // Out of memory while storing a message: nothing sensible to do in a C callback.
  }
}

int Callbacks::recoverable(double t) noexcept {
  if (!(std::abs(t - stall_t) <= kStallSpan)) {
    stall_t = t;
    stall_failures = 0;
  }
  if (++stall_failures < kStallFailures) return 1;
  // The solution itself leaves the domain (a state at its bound): the retries would creep
  // toward the bound with ever smaller steps until max_steps (100000 steps, seconds).
  try {
    std::ostringstream os;
    os << "the solution leaves the model's domain at t = " << t << " (" << kStallFailures
       << " recoverable failures within " << kStallSpan << " s): " << message;
    message = os.str();
    stall_message = message;
  } catch (...) {
  }
  return -1;
}

void Callbacks::clear() {
  exception = nullptr;
  interrupted = false;
  fatal = false;
  message.clear();
  last_error.clear();
}

void Callbacks::fail(const char* solver, const char* function, int flag, const std::string& flag_name, double t) {
  std::string text = last_error.empty() ? std::string("(no message from ") + solver + ")" : last_error;
  std::string cause = message;
  std::exception_ptr inner = exception;
  // A callback that threw: report the time it was called at (the solver's current time is
  // its last good step, before the trial step that called it).
  if (inner) t = exception_t;
  clear();
  SolverError err(solver, function, flag, flag_name, t, text, cause);
  if (inner) {
    // Keep the user's exception reachable as the nested exception.
    try {
      std::rethrow_exception(inner);
    } catch (const Interrupted&) {
      throw;  // not a failure of the solver: as it is
    } catch (...) {
      std::throw_with_nested(err);
    }
  }
  throw err;
}

}  // namespace simmodheli::sundials
