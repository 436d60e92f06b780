// Bindings of the integrators (CVODE BDF/Adams, ARKODE explicit Runge-Kutta): options,
// counters, solutions, and an integrator for systems written as Python callables.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/errors.hpp>
#include <simmodheli/numerics/make_integrator.hpp>

#include "bindings.hpp"
#include "busy_guard.hpp"
#include "field_table.hpp"
#include "interrupts.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

namespace {

// An OdeSystem whose right-hand side and Jacobian are Python callables
// fun(t, x) -> (n,) and jac(t, x) -> (n, n).
class PythonOdeSystem final : public OdeSystem {
 public:
  PythonOdeSystem(int n, py::function fun, py::object jac) : n_(n), fun_(std::move(fun)), jac_(std::move(jac)) {}
  int size() const override { return n_; }
  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot) override {
    py::gil_scoped_acquire gil;
    const Eigen::VectorXd d = interruptible(t, [&] { return fun_(t, Eigen::VectorXd(x)).cast<Eigen::VectorXd>(); });
    check_size("fun(t, x) returned an array of wrong size", n_, d.size());
    xdot = d;
  }
  bool has_jacobian() const override { return !jac_.is_none(); }
  void jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) override {
    py::gil_scoped_acquire gil;
    const Eigen::MatrixXd Jm = interruptible(t, [&] { return jac_(t, Eigen::VectorXd(x)).cast<Eigen::MatrixXd>(); });
    check_size("jac(t, x) rows", n_, Jm.rows());
    check_size("jac(t, x) columns", n_, Jm.cols());
    J = Jm;
  }

 private:
  int n_;
  py::function fun_;
  py::object jac_;
};

// The bound integrator (the one options.method names): solves release the GIL (the Python
// right-hand side takes it back for each call), one thread at a time per object.
struct BoundIntegrator {
  std::unique_ptr<Integrator> integ;
  BusyFlag busy;
};

// IntegratorCapabilities as a dict by field name.
py::dict capabilities_dict(const IntegratorCapabilities& c) {
  return py::dict("error_control"_a = c.error_control, "fixed_step"_a = c.fixed_step, "dense_output"_a = c.dense_output,
                  "jacobian"_a = c.jacobian, "history"_a = c.history, "max_order"_a = c.max_order,
                  "stability_limit_detection"_a = c.stability_limit_detection);
}

// One IntegratorOptions field to and from Python, by its type: the enumerations by name,
// None for atol_vector as the empty array (no per-state tolerances); a value of the wrong
// type is refused by the field's name.
template <class T>
py::object field_to_python(const T& v) {
  return py::cast(v);
}
py::object field_to_python(Method v) { return py::str(to_string(v)); }
py::object field_to_python(ErkTable v) { return py::str(to_string(v)); }
py::object field_to_python(LinearSolver v) { return py::str(to_string(v)); }

template <class T>
void field_from_python(T& out, const char* name, const py::handle& v) {
  try {
    if constexpr (std::is_same_v<T, Method>) {
      out = method_from_string(v.cast<std::string>());
    } else if constexpr (std::is_same_v<T, ErkTable>) {
      out = erk_table_from_string(v.cast<std::string>());
    } else if constexpr (std::is_same_v<T, LinearSolver>) {
      out = linear_solver_from_string(v.cast<std::string>());
    } else if constexpr (std::is_same_v<T, Eigen::VectorXd>) {
      out = v.is_none() ? Eigen::VectorXd() : v.cast<Eigen::VectorXd>();
    } else {
      out = v.cast<T>();
    }
  } catch (const py::cast_error&) {
    const char* kind = std::is_same_v<T, bool>              ? "True or False"
                       : std::is_floating_point_v<T>        ? "a number"
                       : std::is_integral_v<T>              ? "an integer"
                       : std::is_same_v<T, Eigen::VectorXd> ? "a 1-D array of numbers or None"
                                                            : "a name";
    throw std::invalid_argument(std::string("IntegratorOptions.") + name + ": expected " + kind + ", got " +
                                py::repr(v).cast<std::string>());
  }
}

// IntegratorOptions from positional values and keywords (fields_from_args_kwargs).
IntegratorOptions integrator_options_from(const py::args& args, const py::kwargs& kwargs) {
  return fields_from_args_kwargs<IntegratorOptions>(
      "IntegratorOptions", "option", args, kwargs,
      [](auto& out, const char* name, const py::handle& v) { field_from_python(out, name, v); });
}

// The constructor's doc: every field with its default, from the table.
const std::string& options_doc() {
  static const std::string doc = fields_doc<IntegratorOptions>(
      "IntegratorOptions(*values, **options): the options by position (in this order) or by name, each defaulting "
      "to the value given:",
      [](const auto& v) { return field_to_python(v); });
  return doc;
}

}  // namespace

void bind_integrator(py::module_& m) {
  py::class_<IntegratorOptions> options(m, "IntegratorOptions", "Method, tolerances and limits of the integrator.");
  options.def(
      py::init([](const py::args& args, const py::kwargs& kwargs) { return integrator_options_from(args, kwargs); }),
      options_doc().c_str());
  IntegratorOptions::fields([&](const char* name, auto member, const char* doc) {
    using T = std::remove_reference_t<decltype(std::declval<IntegratorOptions&>().*member)>;
    options.def_property(
        name, [member](const IntegratorOptions& o) { return field_to_python(o.*member); },
        [member, name](IntegratorOptions& o, const py::handle& v) { field_from_python<T>(o.*member, name, v); }, doc);
  });
  options.def_static(
      "fields", [] { return fields_rows<IntegratorOptions>([](const auto& v) { return field_to_python(v); }); },
      "The options (C++ IntegratorOptions::fields()), in their positional order: dicts of name, doc and default.");
  options.def("__repr__", [](const IntegratorOptions& o) {
    return fields_repr("IntegratorOptions", o, [](const auto& v) { return field_to_python(v); });
  });

  m.def(
      "method_table",
      [] {
        py::list rows;
        for (const MethodInfo& r : method_table())
          rows.append(py::dict("name"_a = r.name, "method"_a = to_string(r.method),
                               "erk_table"_a = r.method == Method::Erk ? py::cast(to_string(r.erk_table)) : py::none(),
                               "capabilities"_a = capabilities_dict(r.capabilities), "description"_a = r.description));
        return rows;
      },
      "The methods by name (C++ method_table()): name, method, erk_table (or None), capabilities, description.");

  py::class_<IntegratorStats>(m, "IntegratorStats", "The solver's counters, summed over re-initialisations.")
      .def_readonly("steps", &IntegratorStats::steps)
      .def_readonly("rhs_evals", &IntegratorStats::rhs_evals)
      .def_readonly("jac_evals", &IntegratorStats::jac_evals)
      .def_readonly("error_test_failures", &IntegratorStats::error_test_failures)
      .def_readonly("nonlinear_iterations", &IntegratorStats::nonlinear_iterations)
      .def_readonly("nonlinear_convergence_failures", &IntegratorStats::nonlinear_convergence_failures)
      .def_readonly("linear_solver_setups", &IntegratorStats::linear_solver_setups)
      .def_readonly("rhs_evals_for_jacobian", &IntegratorStats::rhs_evals_for_jacobian)
      .def_readonly("stability_order_reductions", &IntegratorStats::stability_order_reductions)
      .def_readonly("last_step", &IntegratorStats::last_step)
      .def_readonly("last_order", &IntegratorStats::last_order)
      .def(
          "as_dict",
          [](const IntegratorStats& s) {
            return py::dict("steps"_a = s.steps, "rhs_evals"_a = s.rhs_evals, "jac_evals"_a = s.jac_evals,
                            "error_test_failures"_a = s.error_test_failures,
                            "nonlinear_iterations"_a = s.nonlinear_iterations,
                            "nonlinear_convergence_failures"_a = s.nonlinear_convergence_failures,
                            "linear_solver_setups"_a = s.linear_solver_setups,
                            "rhs_evals_for_jacobian"_a = s.rhs_evals_for_jacobian,
                            "stability_order_reductions"_a = s.stability_order_reductions);
          },
          "The counters as a dict.");

  py::class_<Solution>(m, "Solution", "Raw output of Integrator.solve: t, x (n_states, n_times).")
      .def_readonly("t", &Solution::t)
      .def_readonly("x", &Solution::x)
      .def_readonly("success", &Solution::success)
      .def_readonly("message", &Solution::message)
      .def_readonly("stats", &Solution::stats);

  py::class_<BoundIntegrator>(m, "Integrator",
                              "The integrator options.method names (CVODE BDF or Adams, ARKODE explicit "
                              "Runge-Kutta) of x' = fun(t, x).")
      .def(py::init([](py::function fun, const Eigen::VectorXd& x0, double t0, py::object jac,
                       const IntegratorOptions& options) {
             auto sys = std::make_shared<PythonOdeSystem>(static_cast<int>(x0.size()), fun, jac);
             auto out = std::make_unique<BoundIntegrator>();
             out->integ = make_integrator(sys, t0, x0, options);
             out->integ->set_interrupt_check(signal_check());  // Ctrl-C between the Python calls too
             return out;
           }),
           "fun"_a, "x0"_a, "t0"_a = 0.0, "jac"_a = py::none(),
           py::arg_v("options", IntegratorOptions(), "IntegratorOptions()"),
           "fun(t, x) -> dx/dt of shape (n,); x0: initial state (n,); t0: initial time; "
           "jac(t, x) -> (n, n) Jacobian d(dx/dt)/dx, or None for CVODE's difference "
           "quotients (used by BDF only); options: IntegratorOptions.")
      .def_property_readonly(
          "capabilities", [](const BoundIntegrator& b) { return capabilities_dict(b.integ->capabilities()); },
          "What the method does: error_control, fixed_step, dense_output, jacobian, history, max_order, "
          "stability_limit_detection.")
      .def(
          "advance_to",
          [](BoundIntegrator& b, double t_out, bool stop) {
            BusyGuard guard(b.busy, "Integrator.advance_to");
            py::gil_scoped_release release;
            return Eigen::VectorXd(b.integ->advance_to(t_out, stop));
          },
          "t_out"_a, "stop"_a = false,
          "Integrate to t_out and return the state there. stop=True: never evaluate the "
          "right-hand side beyond t_out (a stop time). Raises SolverError on failure.")
      .def(
          "solve",
          [](BoundIntegrator& b, const Eigen::VectorXd& t_eval, bool raise_on_failure) {
            BusyGuard guard(b.busy, "Integrator.solve");
            py::gil_scoped_release release;
            return b.integ->solve(t_eval, raise_on_failure);
          },
          "t_eval"_a, "raise_on_failure"_a = true,
          "Output at each time of t_eval (non-decreasing). With raise_on_failure=False a "
          "failure returns the partial solution with success=False.")
      .def(
          "reinit",
          [](BoundIntegrator& b, double t0, const Eigen::VectorXd& x0, double initial_step) {
            BusyGuard guard(b.busy, "Integrator.reinit");
            b.integ->reinit(t0, x0, initial_step);
          },
          "t0"_a, "x0"_a, "initial_step"_a = 0.0,
          "Restart at (t0, x0), e.g. after an input change; counters continue. "
          "initial_step > 0: the first step (0: the option given at construction).")
      .def_property_readonly(
          "t", [](const BoundIntegrator& b) { return b.integ->time(); }, "Current time.")
      .def_property_readonly(
          "x", [](const BoundIntegrator& b) { return Eigen::VectorXd(b.integ->state()); }, "Current state.")
      .def_property_readonly(
          "stats", [](const BoundIntegrator& b) { return b.integ->stats(); }, "Solver counters.")
      .def_property_readonly(
          "warnings", [](const BoundIntegrator& b) { return b.integ->warnings(); }, "The solver's warnings so far.")
      .def_property_readonly(
          "solver", [](const BoundIntegrator& b) { return std::string(b.integ->solver_name()); },
          "'CVODE' or 'ARKODE'.");
  m.attr("CvodeIntegrator") = m.attr("Integrator");  // its former name
}

}  // namespace simmodheli::bindings
