#include "simmodheli/numerics/integrator.hpp"

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "simmodheli/errors.hpp"

namespace simmodheli {

namespace {

// What each method does (IntegratorCapabilities: error control, fixed step, dense output,
// Jacobian, history, max_order, stability-limit detection), and what it is for.
struct NamedMethod {
  Method method;
  const char* name;
  IntegratorCapabilities capabilities;
  const char* description;
};
// clang-format off
constexpr std::array<NamedMethod, 6> kMethods{{
    // capabilities: error_control, fixed_step, dense_output, jacobian, history, max_order, stability_limit_detection
    {Method::Bdf, "bdf", {true, false, true, true, true, true, true},
     "CVODE's backward differentiation formulas (orders 1..5, max_order), Newton iteration with a dense direct "
     "solver and the system's Jacobian (else difference quotients); stability_limit_detection"},
    {Method::Adams, "adams", {true, false, true, false, true, true, false},
     "CVODE's Adams-Moulton formulas (orders 1..12, max_order), fixed-point iteration: no Jacobian"},
    {Method::Erk, "erk", {true, false, true, false, false, false, false},
     "ARKODE's ERKStep: an explicit Runge-Kutta table (erk_table) with an embedded error estimate"},
    {Method::Rk4, "rk4", {false, true, false, false, false, false, false},
     "the classical Runge-Kutta method with fixed steps of at most max_step (required), no error estimate"},
    {Method::Etdrk4, "etdrk4", {false, true, false, true, false, false, false},
     "Cox & Matthews' exponential RK4 (ETDRK4): the Jacobian at the first step integrated exactly, fixed steps "
     "of at most max_step (required), no error estimate"},
    {Method::AdaptiveEtdrk4, "adaptive_etdrk4", {true, false, false, true, false, false, false},
     "ETDRK4 with an embedded second-order error estimate and step-size control on a ladder H/2^k (each rung's "
     "phi functions cached), the Jacobian re-taken on rejections and on the scheduling rule"},
}};
// clang-format on

struct TableInfo {
  ErkTable table;
  const char* name;
  int order;
};
constexpr std::array<TableInfo, 10> kTables{{
    {ErkTable::HeunEuler_2_1_2, "heun_euler_2_1_2", 2},
    {ErkTable::BogackiShampine_4_2_3, "bogacki_shampine_4_2_3", 3},
    {ErkTable::Zonneveld_5_3_4, "zonneveld_5_3_4", 4},
    {ErkTable::CashKarp_6_4_5, "cash_karp_6_4_5", 5},
    {ErkTable::Fehlberg_6_4_5, "fehlberg_6_4_5", 5},
    {ErkTable::DormandPrince_7_4_5, "dormand_prince_7_4_5", 5},
    {ErkTable::Verner_8_5_6, "verner_8_5_6", 6},
    {ErkTable::Fehlberg_13_7_8, "fehlberg_13_7_8", 8},
    {ErkTable::Ark324L2SA_4_2_3, "ark324l2sa_erk_4_2_3", 3},
    {ErkTable::Ark436L2SA_6_3_4, "ark436l2sa_erk_6_3_4", 4},
}};

const NamedMethod& named(Method m) {
  for (const auto& e : kMethods)
    if (e.method == m) return e;
  throw std::invalid_argument("to_string: unknown Method " + std::to_string(static_cast<int>(m)));
}

}  // namespace

std::string to_string(Method m) { return named(m).name; }

IntegratorCapabilities capabilities(Method m) { return named(m).capabilities; }

const std::vector<MethodInfo>& method_table() {
  // The named methods but "erk", which is chosen by its table's name.
  static const std::vector<MethodInfo> table = [] {
    std::vector<MethodInfo> rows;
    const NamedMethod& erk = named(Method::Erk);
    for (const auto& e : kMethods)
      if (e.method != Method::Erk) rows.push_back({e.name, e.method, ErkTable{}, e.capabilities, e.description});
    for (const auto& t : kTables) rows.push_back({t.name, Method::Erk, t.table, erk.capabilities, erk.description});
    return rows;
  }();
  return table;
}

const MethodInfo& method_info(const std::string& name) {
  std::string known;
  for (const MethodInfo& m : method_table()) {
    if (name == m.name) return m;
    known += known.empty() ? m.name : std::string(", ") + m.name;
  }
  throw std::invalid_argument("method = '" + name + "' is not one of " + known);
}

std::string to_string(ErkTable t) {
  for (const auto& e : kTables)
    if (e.table == t) return e.name;
  throw std::invalid_argument("to_string: unknown ErkTable " + std::to_string(static_cast<int>(t)));
}

int erk_order(ErkTable t) {
  for (const auto& e : kTables)
    if (e.table == t) return e.order;
  throw std::invalid_argument("erk_order: unknown ErkTable " + std::to_string(static_cast<int>(t)));
}

Method method_from_string(const std::string& name) {
  std::string known;
  for (const auto& e : kMethods) {
    if (name == e.name) return e.method;
    known += known.empty() ? e.name : std::string(", ") + e.name;
  }
  throw std::invalid_argument("method = '" + name + "' is not one of " + known);
}

ErkTable erk_table_from_string(const std::string& name) {
  std::string known;
  for (const auto& e : kTables) {
    if (name == e.name) return e.table;
    known += known.empty() ? e.name : std::string(", ") + e.name;
  }
  throw std::invalid_argument("erk_table = '" + name + "' is not one of " + known);
}

std::string to_string(LinearSolver s) {
  switch (s) {
    case LinearSolver::EigenDense: return "eigen_dense";
    case LinearSolver::SundialsDense: return "sundials_dense";
  }
  throw std::invalid_argument("to_string: unknown LinearSolver " + std::to_string(static_cast<int>(s)));
}

LinearSolver linear_solver_from_string(const std::string& name) {
  for (LinearSolver s : {LinearSolver::EigenDense, LinearSolver::SundialsDense})
    if (name == to_string(s)) return s;
  throw std::invalid_argument("linear_solver = '" + name + "' is not one of eigen_dense, sundials_dense");
}

FunctionOdeSystem::FunctionOdeSystem(int n, Rhs rhs, Jacobian jac) : n_(n), rhs_(std::move(rhs)), jac_(std::move(jac)) {
  if (n <= 0) throw std::invalid_argument("FunctionOdeSystem: n must be positive, got " + std::to_string(n));
  if (!rhs_) throw std::invalid_argument("FunctionOdeSystem: the right-hand side is empty");
}

void IntegratorOptions::validate(int n) const {
  auto bad = [](const char* name, double v, const char* rule) {
    std::ostringstream os;
    os << "IntegratorOptions." << name << " = " << v << " is invalid: " << rule;
    throw std::invalid_argument(os.str());
  };
  to_string(method);  // an enum value out of range throws
  to_string(linear_solver);
  if (method == Method::Erk) erk_order(erk_table);
  if (!(rtol > 0.0) || !std::isfinite(rtol)) bad("rtol", rtol, "must be positive and finite");
  if (rtol < 1e-15) bad("rtol", rtol, "must be at least 1e-15");
  if (atol_vector.size() == 0) {
    if (!(atol > 0.0) || !std::isfinite(atol)) bad("atol", atol, "must be positive and finite");
  } else {
    check_size("IntegratorOptions.atol_vector size", n, atol_vector.size());
    for (int i = 0; i < n; ++i)
      if (!(atol_vector[i] > 0.0) || !std::isfinite(atol_vector[i]))
        bad(("atol_vector[" + std::to_string(i) + "]").c_str(), atol_vector[i], "must be positive and finite");
  }
  if (max_steps <= 0) bad("max_steps", static_cast<double>(max_steps), "must be positive");
  if (!(max_step >= 0.0)) bad("max_step", max_step, "must be >= 0 (0 means unbounded)");
  if (!(relinearization_threshold >= 0.0) || !std::isfinite(relinearization_threshold))
    bad("relinearization_threshold", relinearization_threshold, "must be finite and >= 0 (0: L frozen)");
  if (capabilities(method).fixed_step && (!(max_step > 0.0) || !std::isfinite(max_step)))
    bad("max_step", max_step,
        ("is the fixed-step " + to_string(method) + "'s step bound and must be positive and finite").c_str());
  if (!(initial_step >= 0.0) || !std::isfinite(initial_step))
    bad("initial_step", initial_step, "must be finite and >= 0 (0 means automatic)");
  if (method == Method::Bdf && (max_order < 0 || max_order > 5))
    bad("max_order", max_order, "BDF order must be 1..5 (0: 5)");
  if (method == Method::Adams && (max_order < 0 || max_order > 12))
    bad("max_order", max_order, "Adams order must be 1..12 (0: 12)");
  if (stability_limit_detection && !capabilities(method).stability_limit_detection)
    throw std::invalid_argument("IntegratorOptions.stability_limit_detection is a BDF option; method is " +
                                to_string(method));
}

Integrator::Integrator(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0, long max_steps)
    : t_(t0), x_(x0), max_steps_(max_steps) {}

Integrator::~Integrator() = default;

void Integrator::set_interrupt_check(InterruptCheck check, long every) {
  if (every < 1)
    throw std::invalid_argument("set_interrupt_check: every = " + std::to_string(every) + " must be >= 1 steps");
  interrupt_ = std::move(check);
  interrupt_every_ = every;
}

void Integrator::poll_interrupt() const {
  if (interrupt_ && interrupt_()) throw Interrupted(t_);
}

void Integrator::check_point(const char* who, double t0, const Eigen::Ref<const Eigen::VectorXd>& x0, int n) {
  check_size((std::string(who) + ": state size").c_str(), n, x0.size());
  if (!std::isfinite(t0)) throw std::invalid_argument(std::string(who) + ": t0 is not finite");
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x0[i]))
      throw std::invalid_argument(std::string(who) + ": state component " + std::to_string(i) + " is not finite");
}

void Integrator::check_construction(const char* who, const OdeSystem* system, double t0,
                                    const Eigen::Ref<const Eigen::VectorXd>& x0, const IntegratorOptions& options,
                                    Method method) {
  if (!system) throw std::invalid_argument(std::string(who) + ": the system is null");
  const int n = system->size();
  if (n <= 0)
    throw std::invalid_argument(std::string(who) + ": the system's size must be positive, got " + std::to_string(n));
  check_point(who, t0, x0, n);
  options.validate(n);
  if (options.method != method)
    throw std::invalid_argument(std::string(who) + ": method = " + to_string(options.method) + " is not " +
                                to_string(method) + "; use make_integrator");
}

void Integrator::evaluate_checked(OdeSystem& system, double t, const Eigen::VectorXd& x, Eigen::VectorXd& k,
                                  IntegratorStats& stats) {
  system.rhs(t, x, k);
  ++stats.rhs_evals;
  if (k.allFinite()) return;
  for (Eigen::Index i = 0; i < k.size(); ++i) {
    if (!std::isfinite(k[i])) {
      std::ostringstream os;
      os << "right-hand side returned a non-finite value (" << k[i] << ") in component " << i << " at t = " << t;
      throw RecoverableError(os.str());
    }
  }
}

void Integrator::check_advance(double t_out) const {
  if (!std::isfinite(t_out))
    throw std::invalid_argument(std::string(solver_name()) + " advance_to: t_out is not finite");
  if (t_out < t_) {
    std::ostringstream os;
    os.precision(17);
    os << solver_name() << " advance_to: t_out = " << t_out << " is before the current time " << t_;
    throw std::invalid_argument(os.str());
  }
}

Solution Integrator::solve(const Eigen::Ref<const Eigen::VectorXd>& t_eval, bool raise_on_failure) {
  const Eigen::Index m = t_eval.size();
  for (Eigen::Index k = 0; k < m; ++k) {
    if (!std::isfinite(t_eval[k]))
      throw std::invalid_argument("solve: t_eval[" + std::to_string(k) + "] is not finite");
    if ((k == 0 && t_eval[k] < t_) || (k > 0 && t_eval[k] < t_eval[k - 1])) {
      std::ostringstream os;
      os.precision(17);
      os << "solve: t_eval must be non-decreasing from the current time " << t_ << ", but t_eval[" << k
         << "] = " << t_eval[k];
      throw std::invalid_argument(os.str());
    }
  }
  const int n = size();
  Solution sol;
  sol.t = t_eval;
  sol.x.resize(n, m);
  sol.message = "The solver successfully reached the end of the integration interval.";
  for (Eigen::Index k = 0; k < m; ++k) {
    try {
      sol.x.col(k) = advance_to(t_eval[k]);
    } catch (const SolverError& e) {
      if (raise_on_failure) throw;
      sol.success = false;
      sol.message = e.what();
      sol.t.conservativeResize(k);
      sol.x.conservativeResize(n, k);
      break;
    }
  }
  sol.stats = stats();
  return sol;
}

Solution Integrator::solve_steps(double t_final, bool raise_on_failure) {
  if (!std::isfinite(t_final) || t_final < t_) {
    std::ostringstream os;
    os.precision(17);
    os << "solve_steps: t_final = " << t_final << " must be finite and not before the current time " << t_;
    throw std::invalid_argument(os.str());
  }
  const int n = size();
  // Flat, amortised storage: no allocation per step.
  std::vector<double> ts{t_};
  std::vector<double> xs(x_.data(), x_.data() + n);
  Solution sol;
  sol.message = "The solver successfully reached the end of the integration interval.";
  long taken = 0;
  try {
    while (t_ < t_final) {
      if (++taken > max_steps_) too_much_work(t_final);
      if (taken % poll_steps() == 0) poll_interrupt();
      step_toward(t_final);
      ts.push_back(t_);
      xs.insert(xs.end(), x_.data(), x_.data() + n);
    }
  } catch (const SolverError& e) {
    if (raise_on_failure) throw;
    sol.success = false;
    sol.message = e.what();
  }  // an interrupt goes on as it is; the next advance clears the one-step stop time
  sol.t = Eigen::Map<const Eigen::VectorXd>(ts.data(), static_cast<Eigen::Index>(ts.size()));
  sol.x = Eigen::Map<const Eigen::MatrixXd>(xs.data(), n, static_cast<Eigen::Index>(ts.size()));
  sol.stats = stats();
  return sol;
}

}  // namespace simmodheli
