#pragma once
// The integrators of the library behind one interface (Integrator): SUNDIALS' CVODE
// (BDF with a dense direct linear solver and the user's exact Jacobian, or Adams-Moulton
// with fixed-point iteration; cvode_integrator.hpp) and ARKODE's explicit Runge-Kutta
// methods (ERKStep with a built-in Butcher table; arkode_integrator.hpp), and two
// fixed-step methods of the library's own, the classical and the exponential RK4
// (rk4_integrator.hpp, exponential_integrator.hpp: FixedStepIntegrator below); make_integrator
// (make_integrator.hpp) builds the one that IntegratorOptions::method names. Every SUNDIALS handle is owned
// (RAII) and the SUNContext is destroyed last. Callbacks never let a C++ exception cross
// into C: it is caught, the solver gets a fatal (or, for RecoverableError, a recoverable)
// return code, and after the solver returns the exception is rethrown as SolverError
// carrying the solver's own message. docs/integrators.md says which method to use when.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace simmodheli {

/// An ODE  x' = f(t, x)  with an optional exact Jacobian df/dx.
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual int size() const = 0;
  virtual void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot) = 0;
  /// Whether jacobian() is implemented; if not, CVODE's difference quotients are used.
  virtual bool has_jacobian() const { return false; }
  /// J(i, j) = d f_i / d x_j. J arrives zeroed.
  virtual void jacobian(double /*t*/, const Eigen::Ref<const Eigen::VectorXd>& /*x*/,
                        Eigen::Ref<Eigen::MatrixXd> /*jac*/) {}
  /// How many scheduling quantities scheduling_rhs() gives: the quantities the Jacobian's
  /// fast modes move with, each scaled so that 1 is its nominal size (the helicopter with a
  /// variable rotor speed: the rotor speed over the nominal one). An
  /// integrator that keeps a Jacobian (ETDRK4) takes it again when one has moved by more
  /// than IntegratorOptions::relinearization_threshold. None by default.
  virtual int n_scheduling() const { return 0; }
  /// f(t, x) into xdot, as rhs(), and the scheduling quantities at (t, x) into s.
  virtual void scheduling_rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot,
                              Eigen::Ref<Eigen::VectorXd> /*s*/) {
    rhs(t, x, xdot);
  }
};

/// An OdeSystem made of two callables.
class FunctionOdeSystem final : public OdeSystem {
 public:
  using Rhs = std::function<void(double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd>)>;
  using Jacobian = std::function<void(double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd>)>;
  FunctionOdeSystem(int n, Rhs rhs, Jacobian jac = nullptr);
  int size() const override { return n_; }
  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot) override {
    rhs_(t, x, xdot);
  }
  bool has_jacobian() const override { return static_cast<bool>(jac_); }
  void jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> jac) override {
    jac_(t, x, jac);
  }

 private:
  int n_;
  Rhs rhs_;
  Jacobian jac_;
};

/// Polled by long runs while they run (e.g. for Ctrl-C): true stops the run; an exception it
/// throws ends the run with that exception, as it is. (The closed loop polls it every
/// kInterruptPollSamples samples, an integrator every kInterruptPollSteps internal steps.)
using InterruptCheck = std::function<bool()>;
inline constexpr long kInterruptPollSteps = 1000;

/// The integration method.
enum class Method {
  Bdf,     ///< CVODE, backward differentiation formulas (orders 1..5), Newton with a dense direct solver
  Adams,   ///< CVODE, Adams-Moulton (orders 1..12), fixed-point iteration (no Jacobian)
  Erk,     ///< ARKODE ERKStep, an explicit Runge-Kutta method with an embedded error estimate
  Rk4,     ///< the classical Runge-Kutta method with fixed steps of at most max_step (rk4_integrator.hpp)
  Etdrk4,  ///< Cox & Matthews' exponential RK4, fixed steps of at most max_step, L frozen (exponential_integrator.hpp)
  AdaptiveEtdrk4,  ///< ETDRK4 with an embedded error estimate and steps on a ladder
                   ///< (adaptive_exponential_integrator.hpp)
};

/// ARKODE's built-in explicit Butcher tables (ARKODE_<NAME>_<stages>_<embedding>_<order>).
enum class ErkTable {
  HeunEuler_2_1_2,
  BogackiShampine_4_2_3,
  Zonneveld_5_3_4,
  CashKarp_6_4_5,
  Fehlberg_6_4_5,
  DormandPrince_7_4_5,
  Verner_8_5_6,
  Fehlberg_13_7_8,
  // The explicit halves of Kennedy and Carpenter's additive Runge-Kutta pairs ARK3(2)4L[2]SA
  // and ARK4(3)6L[2]SA: long imaginary-axis stability intervals (2.5 on 4 stages, 4.0 on 6),
  // for lightly damped oscillatory modes (docs/integrators.md).
  Ark324L2SA_4_2_3,
  Ark436L2SA_6_3_4,
};

/// The dense direct linear solver behind CVODE's Newton iteration (BDF).
enum class LinearSolver {
  EigenDense,     ///< Eigen's partial-pivoting LU (default; faster for these small systems)
  SundialsDense,  ///< SUNDIALS' SUNLinSol_Dense
};

/// Names used in messages and by the Python interface: "bdf", "adams", "erk", "rk4", "etdrk4",
/// "adaptive_etdrk4"; the tables
/// by ARKODE's names in lower case: "heun_euler_2_1_2", ..., "dormand_prince_7_4_5",
/// "verner_8_5_6", "fehlberg_13_7_8", "ark324l2sa_erk_4_2_3", "ark436l2sa_erk_6_3_4".
std::string to_string(Method m);
std::string to_string(ErkTable t);
/// The inverse of to_string; std::invalid_argument listing the known names.
Method method_from_string(const std::string& name);
ErkTable erk_table_from_string(const std::string& name);
/// "eigen_dense", "sundials_dense"; the inverse refuses an unknown name, listing the known ones.
std::string to_string(LinearSolver s);
LinearSolver linear_solver_from_string(const std::string& name);
/// The order of a table's main method (2..8).
int erk_order(ErkTable t);

/// What a method does, declared once per method (its row of method_table()) and by each
/// integrator (Integrator::capabilities()), instead of options and hooks that another
/// method ignores.
struct IntegratorCapabilities {
  /// Steps chosen by a local error estimate against rtol and atol. Without it the
  /// tolerances are validated but not used.
  bool error_control = false;
  /// Equal steps of at most IntegratorOptions::max_step between output times (required,
  /// > 0); with error control max_step only caps the steps (0: unbounded).
  bool fixed_step = false;
  /// May step past an output time and interpolate back (advance_to with stop = false);
  /// without it every output time is the end of a step.
  bool dense_output = false;
  /// Uses df/dx (the system's exact Jacobian, else difference quotients).
  bool jacobian = false;
  /// A multistep method: its history survives an input change (rhs_changed() keeps it).
  bool history = false;
  /// Takes IntegratorOptions::max_order (else the method fixes its order).
  bool max_order = false;
  /// Takes IntegratorOptions::stability_limit_detection.
  bool stability_limit_detection = false;
};

/// A method by the name a user gives (IntegratorOptions::method, the Python method=): the
/// named methods, then one row per ARKODE table (method Erk with that table).
struct MethodInfo {
  const char* name;
  Method method;
  ErkTable erk_table;  ///< with Method::Erk
  IntegratorCapabilities capabilities;
  const char* description;
};
/// "bdf", "adams", "rk4", "etdrk4", then the tables of ErkTable ("heun_euler_2_1_2", ...).
const std::vector<MethodInfo>& method_table();
/// The row of a name of method_table(); std::invalid_argument listing the names otherwise.
const MethodInfo& method_info(const std::string& name);
/// A method's capabilities (the same for every table of Erk).
IntegratorCapabilities capabilities(Method m);

struct IntegratorOptions {
  // (rtol and atol first: IntegratorOptions{rtol, atol} keeps working.)
  double rtol = 1e-8;
  /// Scalar absolute tolerance, used when atol_vector is empty.
  double atol = 1e-10;
  /// Per-component absolute tolerances (size n) if not empty.
  Eigen::VectorXd atol_vector;
  long max_steps = 100000;  ///< between two output times
  /// 0: unbounded. With Method::Rk4 and Method::Etdrk4 the step bound itself (> 0): each
  /// interval between output times is divided into the fewest equal steps no longer than it.
  double max_step = 0.0;
  double initial_step = 0.0;  ///< 0: the solver's estimate
  /// The largest order of the multistep methods: BDF 1..5, Adams 1..12 (0: the method's
  /// largest, 5 or 12). Not used by the explicit Runge-Kutta methods (the table sets it).
  int max_order = 0;
  LinearSolver linear_solver = LinearSolver::EigenDense;
  Method method = Method::Bdf;
  ErkTable erk_table = ErkTable::Ark436L2SA_6_3_4;  ///< with Method::Erk
  /// BDF: CVODE's stability-limit detection (CVodeSetStabLimDet), which lowers the order
  /// when the solution shows the growth of a BDF instability (BDF3..5 near the imaginary
  /// axis: the lightly damped rotor and bar modes).
  bool stability_limit_detection = false;
  /// Etdrk4: L is taken again at the start of a step where a scheduling quantity of the
  /// system (OdeSystem::n_scheduling) has moved by more than this since L was taken; 0
  /// keeps L frozen at the first step (docs/integrators.md).
  double relinearization_threshold = 0.0;
  /// Throws std::invalid_argument naming the bad option.
  void validate(int n) const;

  /// Every option, once: visitor(name, member pointer, doc) in declaration order. The
  /// bindings (construction by position and keyword, the attributes, repr, their docs)
  /// read it; a new option is one line here.
  template <class Visitor>
  static void fields(Visitor&& v) {
    v("rtol", &IntegratorOptions::rtol, "relative tolerance");
    v("atol", &IntegratorOptions::atol, "scalar absolute tolerance, used when atol_vector is empty");
    v("atol_vector", &IntegratorOptions::atol_vector, "absolute tolerances, one per state (empty or None: atol)");
    v("max_steps", &IntegratorOptions::max_steps, "steps allowed between two output times");
    v("max_step", &IntegratorOptions::max_step,
      "largest step (0: unbounded); for rk4 and etdrk4 the step bound itself, for adaptive_etdrk4 the base step H "
      "(steps H / 2^k)");
    v("initial_step", &IntegratorOptions::initial_step, "the first step (0: the solver's estimate)");
    v("max_order", &IntegratorOptions::max_order, "largest order of BDF (1..5) or Adams (1..12); 0: the largest");
    v("linear_solver", &IntegratorOptions::linear_solver,
      "BDF's dense linear solver: 'eigen_dense' (Eigen's LU, the default) or 'sundials_dense'");
    v("method", &IntegratorOptions::method,
      "'bdf' (CVODE), 'adams' (CVODE), 'erk' (ARKODE explicit Runge-Kutta with erk_table), 'rk4' (classical "
      "Runge-Kutta, fixed steps), 'etdrk4' (Cox & Matthews' exponential RK4, the Jacobian at the start frozen, fixed "
      "steps) or 'adaptive_etdrk4' (ETDRK4 with an embedded error estimate)");
    v("erk_table", &IntegratorOptions::erk_table,
      "the Butcher table of 'erk', by ARKODE's name in lower case, e.g. 'ark436l2sa_erk_6_3_4', "
      "'dormand_prince_7_4_5'");
    v("stability_limit_detection", &IntegratorOptions::stability_limit_detection,
      "BDF: CVODE's stability-limit detection (lowers the order where a BDF instability grows)");
    v("relinearization_threshold", &IntegratorOptions::relinearization_threshold,
      "etdrk4, adaptive_etdrk4: L is taken again where a scheduling quantity (the rotor speed over the nominal one) "
      "has moved by more than this since L was taken (0: L frozen)");
  }
};

/// The solver's counters, accumulated since construction (they survive reinit()).
struct IntegratorStats {
  long steps = 0;
  long rhs_evals = 0;  ///< by the integrator, not counting those for difference quotients
  long jac_evals = 0;
  long error_test_failures = 0;
  long nonlinear_iterations = 0;
  long nonlinear_convergence_failures = 0;
  long linear_solver_setups = 0;
  long rhs_evals_for_jacobian = 0;      ///< used by difference-quotient Jacobians
  long stability_order_reductions = 0;  ///< BDF orders lowered by stability-limit detection
  double last_step = 0.0;
  int last_order = 0;
};

/// Result of Integrator::solve: states shaped (n_states, n_times).
struct Solution {
  Eigen::VectorXd t;
  Eigen::MatrixXd x;
  bool success = true;
  std::string message;
  IntegratorStats stats;
};

/// The interface of every integrator. Not copyable; the system must outlive it (it is
/// shared to make that easy).
class Integrator {
 public:
  virtual ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  /// Restart at (t0, x0), e.g. after a discontinuous change of the system; the counters go
  /// on. initial_step > 0 sets the first step (e.g. the last one taken, so that a restart
  /// after a small change does not creep up from the solver's tiny estimate); 0 keeps the
  /// option given at construction.
  virtual void reinit(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0, double initial_step = 0.0) = 0;

  /// The right-hand side changed discontinuously at the current time, the state did not
  /// (a zero-order-hold input changed at a sample where the integrator stopped): the
  /// explicit methods recompute f here and go on with their step size (they carry no
  /// other history; ERKStepReset); the multistep methods keep their history, and their
  /// local error test absorbs the jump.
  virtual void rhs_changed() = 0;

  /// Integrate to t_out (> current time) and return the state there. With stop = false
  /// the solver may step past t_out and interpolate back; with stop = true it never
  /// evaluates the right-hand side beyond t_out (a stop time), so the system may change
  /// discontinuously there and integration go on. Throws SolverError on failure.
  virtual const Eigen::VectorXd& advance_to(double t_out, bool stop = false) = 0;

  /// Output at each time of t_eval (non-decreasing, starting at or after the current
  /// time). With raise_on_failure false, a failure ends the solution early with
  /// success = false and the solver's message instead of throwing.
  Solution solve(const Eigen::Ref<const Eigen::VectorXd>& t_eval, bool raise_on_failure = true);

  /// Integrate to t_final and return the solution at every internal step, starting with
  /// the current point (one-step mode with a stop time at t_final).
  Solution solve_steps(double t_final, bool raise_on_failure = true);

  double time() const { return t_; }
  const Eigen::VectorXd& state() const { return x_; }
  int size() const { return static_cast<int>(x_.size()); }
  virtual IntegratorStats stats() const = 0;
  /// The solver's warnings (e.g. "t + h = t") received since construction.
  virtual const std::vector<std::string>& warnings() const = 0;
  /// "CVODE", "ARKODE", "RK4" or "ETDRK4".
  virtual const char* solver_name() const = 0;
  /// What this integrator does (its method's row of method_table()).
  virtual IntegratorCapabilities capabilities() const = 0;

  /// Polled every `every` internal steps of advance_to and solve_steps (CVODE and ARKODE
  /// return from their solver every `every` steps, counted against max_steps, and go on
  /// where they stopped: the solution is the same to the bit): true throws Interrupted, an
  /// exception of the check propagates as it is. The integrator is then at a point it
  /// reached (the fixed-step methods: the start of the interval) and can go on. An empty
  /// check (the default) is never polled.
  void set_interrupt_check(InterruptCheck check, long every = kInterruptPollSteps);

 protected:
  Integrator(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0, long max_steps);
  /// One internal step toward t_final, never evaluating beyond it; updates t_ and x_.
  /// Throws SolverError (x_ and t_ then hold where the solver stopped).
  /// A method with dense output leaves its stop time set until the next advance_to.
  virtual void step_toward(double t_final) = 0;
  /// The SolverError for too many steps in solve_steps (one step per call: counted here).
  [[noreturn]] virtual void too_much_work(double t_final) = 0;
  void check_advance(double t_out) const;
  /// The interrupt check (Interrupted when it returns true); a no-op without one.
  void poll_interrupt() const;
  /// Steps between two polls: max_steps_ without a check (no polling).
  long poll_steps() const { return interrupt_ ? interrupt_every_ : max_steps_; }
  bool polled() const { return static_cast<bool>(interrupt_); }
  static void check_point(const char* who, double t0, const Eigen::Ref<const Eigen::VectorXd>& x0, int n);
  /// The construction checks of the library's own methods: a system of positive size, a
  /// finite start point of that size, valid options naming `method` (std::invalid_argument
  /// naming the offending value, for `who`).
  static void check_construction(const char* who, const OdeSystem* system, double t0,
                                 const Eigen::Ref<const Eigen::VectorXd>& x0, const IntegratorOptions& options,
                                 Method method);
  /// f(t, x) into k, counted in stats; RecoverableError naming a non-finite component.
  static void evaluate_checked(OdeSystem& system, double t, const Eigen::VectorXd& x, Eigen::VectorXd& k,
                               IntegratorStats& stats);

  double t_ = 0.0;
  Eigen::VectorXd x_;
  long max_steps_ = 0;

 private:
  InterruptCheck interrupt_;
  long interrupt_every_ = kInterruptPollSteps;
};

// What the fixed-step one-step methods share (Rk4Integrator, ExponentialRk4Integrator):
// between the current time and each output time the fewest equal steps no longer than
// IntegratorOptions::max_step, so every output (every sample of a zero-order hold) is a
// step's end, a held input that changes there never falls inside a step, and no
// right-hand side is evaluated beyond it; no error estimate, so the cost is known in
// advance. A recoverable failure of the right-hand side (RecoverableError, a non-finite
// derivative or state) is retried from the start of the interval with twice as many
// steps, up to four times; the failures are SolverErrors of the method's solver name
// (<NAME>_REPTD_RHSFUNC_ERR, <NAME>_RHSFUNC_FAIL with the right-hand side's exception
// nested, <NAME>_TOO_MUCH_WORK), with ARKODE's numbers for the same failures.
class FixedStepIntegrator : public Integrator {
 public:
  /// Moves the point; a method with state of its own adjusts it in restarted().
  void reinit(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0, double initial_step = 0.0) override;
  /// Nothing to do: every step starts with a fresh evaluation of f.
  void rhs_changed() override {}
  /// Equal steps no longer than max_step from the current time to exactly t_out (stop is
  /// implied: no evaluation beyond t_out).
  const Eigen::VectorXd& advance_to(double t_out, bool stop = false) override;
  IntegratorStats stats() const override { return stats_; }
  const std::vector<std::string>& warnings() const override { return warnings_; }
  const char* solver_name() const override { return solver_; }
  IntegratorCapabilities capabilities() const override { return simmodheli::capabilities(method_); }
  /// The largest step (IntegratorOptions::max_step).
  double max_step() const { return max_step_; }

 protected:
  /// Checks the system, the point and the options (options.method must be `method`, and
  /// max_step positive and finite): std::invalid_argument naming the offending value.
  FixedStepIntegrator(const char* solver, const char* who, Method method, std::shared_ptr<OdeSystem> system, double t0,
                      const Eigen::Ref<const Eigen::VectorXd>& x0, const IntegratorOptions& options);

  /// One step of size h from (t, x) into x_next (never x itself); may throw
  /// RecoverableError. A non-finite x_next is treated as a recoverable failure.
  virtual void step(double t, double h, const Eigen::VectorXd& x, Eigen::VectorXd& x_next) = 0;
  /// Called before the steps of an interval, at (t_, x_), with their size h.
  virtual void begin_interval(double /*h*/) {}
  /// Called by reinit() after the point moved (moved: it is not the previous one).
  virtual void restarted(bool /*moved*/) {}
  /// f(t, x) into k, counted; RecoverableError naming a non-finite component.
  void evaluate(double t, const Eigen::VectorXd& x, Eigen::VectorXd& k);

  std::shared_ptr<OdeSystem> system_;
  IntegratorStats stats_;

 private:
  void step_toward(double t_final) override;
  [[noreturn]] void too_much_work(double t_final) override;
  /// n equal steps from (t_, x_) to t_out, retried with twice the steps after a
  /// recoverable failure; SolverError (named for `function`) when the retries fail.
  void interval(const char* function, double t_out, long n);
  /// n equal steps from (t_, x_) to t_out; false (t_, x_ restored) on a recoverable failure.
  bool try_interval(double t_out, long n);
  /// The number of equal steps of at most max_step over [t_, t_out].
  long steps_for(double t_out) const;
  std::string flag(const char* what) const { return std::string(solver_) + "_" + what; }

  const char* solver_;
  const char* who_;
  Method method_;
  double max_step_ = 0.0;
  Eigen::VectorXd x_next_, x_start_;
  std::vector<std::string> warnings_;
  std::string failure_;  // the last recoverable failure's message
  double failure_t_ = 0.0;
};

}  // namespace simmodheli
