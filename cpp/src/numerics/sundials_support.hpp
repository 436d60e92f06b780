#pragma once
// What the CVODE and ARKODE wrappers share (internal to the library, not installed):
// RAII owners of the SUNDIALS handles, the compiled N_Vector and dense-matrix kernels, the
// dense linear solver on Eigen's LU, and the callback state that keeps C++ exceptions out
// of C (a callback stores what went wrong and returns a code; the wrapper rethrows it as
// SolverError with the solver's own message once the solver has returned).
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <exception>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "simmodheli/numerics/integrator.hpp"

namespace simmodheli::sundials {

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
using Context = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using Vector = std::unique_ptr<_generic_N_Vector, VectorDeleter>;
using Matrix = std::unique_ptr<_generic_SUNMatrix, MatrixDeleter>;
using LinearSolver = std::unique_ptr<_generic_SUNLinearSolver, LinearSolverDeleter>;

/// A new SUNContext (throws std::runtime_error naming `who` if SUNDIALS cannot make one).
Context make_context(const char* who);

/// A serial vector of length n with the compiled kernels installed (throws bad_alloc).
/// The content layout is SUNDIALS' serial one, so N_VGetArrayPointer and the NV_*_S macros
/// work unchanged; its clones carry the kernels too.
Vector new_vector(sunindextype n, SUNContext ctx);
/// A dense n x n matrix with the compiled copy / scale-add-identity / zero kernels.
Matrix new_dense_matrix(sunindextype n, SUNContext ctx);
/// A direct linear solver on Eigen's partial-pivoting LU (no allocation in setup/solve).
LinearSolver eigen_lu_solver(int n, SUNContext ctx);

/// The solver-specific calls the wrappers' error paths need (CVODE, ARKODE's ERKStep).
struct SolverCalls {
  const char* solver;                           // "CVODE"
  int (*current_time)(void* mem, realtype* t);  // CVodeGetCurrentTime
  char* (*flag_name)(long flag);                // CVodeGetReturnFlagName (malloc'ed)
  /// The name of a return flag ("CV_TOO_MUCH_WORK").
  std::string name_of(int flag) const;
};

/// std::invalid_argument naming `who` unless the initial step h is finite and >= 0.
void check_initial_step(const char* who, double h);
/// The system's size, after checking that it exists and is positive (std::invalid_argument).
int checked_size(const char* who, const OdeSystem* system);

/// The state shared by an integrator and its C callbacks (user_data points to it).
struct Callbacks {
  std::shared_ptr<OdeSystem> system;
  int n = 0;
  // What went wrong inside a callback, rethrown after the solver returns.
  std::exception_ptr exception;
  bool interrupted = false;  // an Interrupted was thrown: every callback fails until clear()
  bool fatal = false;        // a callback returned -1 (fatal) since clear()
  std::string message;
  double exception_t = 0.0;  // the time the throwing callback was called at
  // The solver's own error messages (from its error handler instead of stderr).
  std::string last_error;
  std::vector<std::string> warnings;

  /// CVRhsFn / ARKRhsFn: never throws. Returns 0, 1 (recoverable: RecoverableError or a
  /// non-finite derivative) or -1 (fatal: any other exception, kept for the rethrow).
  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* user_data) noexcept;
  /// CVErrHandlerFn / ARKErrHandlerFn: the message is stored (warnings apart), never printed.
  static void error_handler(int code, const char* module, const char* function, char* msg, void* user_data) noexcept;
  /// The dense Jacobian (CVLsJacFn), for CVODE's Newton iteration.
  static int jacobian(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user_data, N_Vector, N_Vector,
                      N_Vector) noexcept;

  /// A recoverable failure at t (message set): 1, the solver retries a smaller step; -1
  /// (fatal) at the kStallFailures-th within kStallSpan of one another, where the solution
  /// itself leaves the domain and the retries would only creep toward its edge.
  int recoverable(double t) noexcept;
  static constexpr int kStallFailures = 50;
  static constexpr double kStallSpan = 1e-6;  // [s]
  double stall_t = -1e300;
  int stall_failures = 0;
  std::string stall_message;  // the last stall's message, kept until reinit

  /// Forget what the last solver call left behind (before the next one).
  void clear();
  /// Throw SolverError(solver, function, flag, flag_name, t) with the solver's message and
  /// the callback's cause; a callback's own exception becomes the nested one.
  [[noreturn]] void fail(const char* solver, const char* function, int flag, const std::string& flag_name, double t);
  /// The same at the solver's current time (mem may be null: t = 0).
  [[noreturn]] void fail(const SolverCalls& api, void* mem, const char* function, int flag);
  /// fail(api, mem, function, flag) for a negative flag (a SUNDIALS call that failed).
  void check(const SolverCalls& api, void* mem, const char* function, int flag) {
    if (flag < 0) fail(api, mem, function, flag);
  }
  /// SolverError for max_steps taken before t_final by a one-step loop (solve_steps), which
  /// the solver's own per-call mxstep count does not see; the cause is a stall at the
  /// domain's edge if there was one (recoverable()).
  [[noreturn]] void too_much_work(const SolverCalls& api, const char* function, int flag, double t, double t_final,
                                  long max_steps) const;
};

/// One solver call toward t_out made in calls of at most `every` steps (set_max(n) sets
/// the solver's mxstep, evolve() makes the call and returns its flag), poll() between them:
/// the solver returns too_much_work after `every` steps and its next call goes on where it
/// stopped, so the solution is the one of a single call. The steps count against
/// max_steps: the solver's own too_much_work (and its message) comes at the same step as
/// in one call. With every >= max_steps, one call as it is. mxstep is max_steps afterwards.
template <class SetMax, class Evolve, class Poll>
int evolve_in_calls(long max_steps, long every, int too_much_work, SetMax set_max, Evolve evolve, Poll poll) {
  if (every >= max_steps) return evolve();
  struct Restore {  // mxstep back to max_steps however the loop ends (poll() may throw)
    SetMax& set;
    long n;
    ~Restore() { set(n); }
  } restore{set_max, max_steps};
  for (long left = max_steps;;) {
    const long chunk = left < every ? left : every;
    set_max(chunk);
    const int flag = evolve();
    if (flag != too_much_work || chunk == left) return flag;
    left -= chunk;
    poll();
  }
}

/// Copies between SUNDIALS vectors and Eigen.
inline Eigen::Map<Eigen::VectorXd> view(N_Vector v) {
  return Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(v), NV_LENGTH_S(v));
}

}  // namespace simmodheli::sundials
