// Bindings of the simulation functions and the fixed-rate Simulator.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/simulation/accuracy.hpp>
#include <simmodheli/simulation/solver_settings.hpp>
#include <simmodheli/simulation/simulation.hpp>

#include "bindings.hpp"
#include "busy_guard.hpp"
#include "field_table.hpp"
#include "interrupts.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

namespace {
// The bound Simulator: steps release the GIL, one thread at a time per object.
struct BoundSimulator : Simulator {
  using Simulator::Simulator;
  BusyFlag busy;
};
}  // namespace

namespace {

// One SolverSettings field to and from Python by its type: the preset by name, an unset
// optional as None, the per-state tolerances as an array (None: none); a value of the wrong
// type is refused by the field's name.
py::object setting_to_python(const std::optional<Accuracy>& v) { return v ? py::cast(to_string(*v)) : py::none(); }
template <class T>
py::object setting_to_python(const T& v) {
  return py::cast(v);
}

template <class T>
void setting_from_python(T& out, const char* name, const py::handle& v) {
  if constexpr (std::is_same_v<T, std::optional<Accuracy>>) {
    if (v.is_none()) {
      out.reset();
      return;
    }
    std::string preset;
    cast_field(preset, "SolverSettings", name, v);
    out = accuracy_from_string(preset);
  } else if constexpr (std::is_same_v<T, Eigen::VectorXd>) {
    if (v.is_none())
      out.resize(0);
    else
      cast_field(out, "SolverSettings", name, v);
  } else {
    cast_field(out, "SolverSettings", name, v);
  }
}

// SolverSettings from keywords (fields_from_kwargs); a method by a name method_table() does
// not know is refused, listing the methods.
SolverSettings solver_settings_from(const py::kwargs& kwargs) {
  SolverSettings s = fields_from_kwargs<SolverSettings>(
      "SolverSettings", "setting", kwargs,
      [](auto& out, const char* name, const py::handle& v) { setting_from_python(out, name, v); });
  if (s.method) method_info(*s.method);  // a bad name is refused here, listing the names
  return s;
}

// The class's doc: every setting with its default, from the table.
const std::string& solver_settings_doc() {
  static const std::string doc = fields_doc<SolverSettings>(
      "One run's solver settings: an accuracy preset (or None: BDF at rtol 1e-6, atol 1e-8, 'restart') and the "
      "overrides; apply_solver_settings resolves them. The settings, each defaulting to the value given:",
      [](const auto& v) { return setting_to_python(v); });
  return doc;
}

}  // namespace

void bind_simulation(py::module_& m) {
  m.def(
      "simulate_constant",
      [](std::shared_ptr<Helicopter> model, const Eigen::VectorXd& x0, double t_final, const Eigen::VectorXd& u,
         const Eigen::VectorXd& t_eval, const IntegratorOptions& options, bool raise_on_failure,
         const Eigen::Vector3d& wind_ned) {
        return simulate(model, x0, t_final, u, t_eval, options, raise_on_failure, wind_ned, signal_check());
      },
      py::call_guard<py::gil_scoped_release>(), "model"_a, "x0"_a, "t_final"_a, "u"_a, "t_eval"_a, "options"_a,
      "raise_on_failure"_a = true, "wind_ned"_a = Eigen::Vector3d::Zero().eval(),
      "Integrate from (0, x0) to t_final under the constant input u, entirely in C++ with the GIL released "
      "(the signal handlers run every 1000 steps: Ctrl-C raises KeyboardInterrupt); output at t_eval (empty: "
      "every internal step of the integrator).");
  m.def(
      "simulate_function",
      [](std::shared_ptr<Helicopter> model, const Eigen::VectorXd& x0, double t_final,
         std::function<Eigen::VectorXd(double, const Eigen::VectorXd&)> u, const Eigen::VectorXd& t_eval,
         const IntegratorOptions& options, bool raise_on_failure, const Eigen::Vector3d& wind_ned) {
        if (!u) throw std::invalid_argument("simulate: the input function is empty");
        // Through a dynamic vector: a wrong size is then an error message, not a fixed-capacity
        // overflow. The GIL is released; pybind11's wrapper of the Python law takes it back for
        // each call of u(t, x) (and to copy or drop the callable).
        InputFunction law = [u = std::move(u), n = model->n_inputs()](double t, const Eigen::VectorXd& x) {
          const Eigen::VectorXd v = interruptible(t, [&] { return u(t, x); });
          if (v.size() != n)
            throw std::invalid_argument("the input function returned " + std::to_string(v.size()) +
                                        " inputs, expected " + std::to_string(n));
          return InputVector<double>(v);
        };
        return simulate(model, x0, t_final, std::move(law), t_eval, options, raise_on_failure, wind_ned,
                        signal_check());
      },
      py::call_guard<py::gil_scoped_release>(), "model"_a, "x0"_a, "t_final"_a, "u"_a, "t_eval"_a, "options"_a,
      "raise_on_failure"_a = true, "wind_ned"_a = Eigen::Vector3d::Zero().eval(),
      "As simulate_constant, with the input law u(t, x) -> the model's inputs, called in every right-hand side.");
  py::enum_<InputChange>(m, "InputChange", "What the Simulator does with the integrator when the held input changes.")
      .value("restart", InputChange::Restart, "Restart at the sample with the solver's first-step estimate.")
      .value("restart_keep_step", InputChange::RestartKeepStep, "Restart with the last step as the first.")
      .value("continue_", InputChange::Continue,
             "No restart: stop exactly at each sample and go on (CVODE with its history; an explicit "
             "Runge-Kutta method evaluates f anew there and keeps its step).");
  m.def(
      "accuracy_preset",
      [](const Helicopter& model, const std::string& name) {
        const AccuracyPreset p = accuracy_preset(model, accuracy_from_string(name));
        return py::make_tuple(p.options, p.on_input_change);
      },
      "model"_a, "accuracy"_a,
      "(IntegratorOptions, InputChange) of the accuracy preset 'fast', 'balanced' or 'accurate' for this "
      "model (its states set the absolute tolerances, its rotor speed mr_omega the fixed step of 'fast').");
  m.def(
      "accuracy_table",
      [] {
        py::list rows;
        for (const AccuracyInfo& r : accuracy_table()) rows.append(py::make_tuple(r.name, r.description));
        return rows;
      },
      "The accuracy presets (name, description), in the order fast, balanced, accurate.");
  py::class_<SolverSettings> settings(m, "SolverSettings", solver_settings_doc().c_str());
  settings.def(py::init([](const py::kwargs& kwargs) { return solver_settings_from(kwargs); }),
               "SolverSettings(**settings): each setting by name (SolverSettings.fields()), None where not given.");
  SolverSettings::fields([&](const char* name, auto member, const char* doc) {
    settings.def_property_readonly(
        name, [member](const SolverSettings& s) { return setting_to_python(s.*member); }, doc);
  });
  settings.def_static(
      "fields", [] { return fields_rows<SolverSettings>([](const auto& v) { return setting_to_python(v); }); },
      "The settings (C++ SolverSettings::fields()): dicts of name, doc and default.");
  settings.def("__repr__", [](const SolverSettings& s) {
    return fields_repr("SolverSettings", s, [](const auto& v) { return setting_to_python(v); });
  });
  m.def(
      "apply_solver_settings",
      [](const Helicopter& model, const SolverSettings& settings) {
        const AccuracyPreset p = apply_solver_settings(model, settings);
        return py::make_tuple(p.options, p.on_input_change);
      },
      "model"_a, "settings"_a,
      "(IntegratorOptions, InputChange) of the settings for this model: the preset's (or the plain ones) with the "
      "overrides.");
  m.def("state_atol", py::overload_cast<const std::vector<std::string>&, double, double>(&state_atol), "state_names"_a,
        "scale"_a = 1.0, "rotor_rate_atol"_a = 0.0,
        "Absolute tolerances by state name (for rtol 1e-4) times scale; rotor_rate_atol > 0 replaces "
        "that of the flapping and bar rates.");
  py::class_<BoundSimulator>(m, "Simulator", "Fixed-rate stepping of the helicopter with a zero-order hold.")
      .def(py::init([](std::shared_ptr<Helicopter> model, const Eigen::VectorXd& x0, double t0,
                       const IntegratorOptions& options, InputChange on_input_change) {
             auto sim = std::make_unique<BoundSimulator>(model, x0, t0, options, on_input_change);
             sim->set_interrupt_check(signal_check());  // Ctrl-C inside a long step
             return sim;
           }),
           "model"_a, "x0"_a, "t0"_a = 0.0, py::arg_v("options", IntegratorOptions(), "IntegratorOptions()"),
           "on_input_change"_a = InputChange::Restart,
           "model: HelicopterModel; x0: initial state; t0: initial time; options: IntegratorOptions; "
           "on_input_change: InputChange policy at a changed input.")
      .def(
          "set_wind",
          [](BoundSimulator& s, const Eigen::Vector3d& wind_ned, const Eigen::Vector3d& rate,
             const Eigen::Vector3d& acceleration, const Eigen::Vector3d& jerk) {
            BusyGuard guard(s.busy, "Simulator.set_wind");
            s.set_wind(wind_ned, rate, acceleration, jerk);
          },
          "wind_ned"_a, "rate"_a = Eigen::Vector3d::Zero().eval(), "acceleration"_a = Eigen::Vector3d::Zero().eval(),
          "jerk"_a = Eigen::Vector3d::Zero().eval(),
          "The uniform wind (north, east, down) [m/s] from the next step on: held, or varying from wind_ned now "
          "with rate [m/s^2], acceleration [m/s^3] and jerk [m/s^4] (a cubic in time; give each step the last "
          "one's end value for a continuous wind).")
      .def_property_readonly("wind", &BoundSimulator::wind, "The wind now (NED) [m/s].")
      .def_property_readonly("wind_rate", &BoundSimulator::wind_rate, "Its rate of change [m/s^2].")
      .def(
          "step",
          [](BoundSimulator& s, const Eigen::VectorXd& u, double dt) {
            BusyGuard guard(s.busy, "Simulator.step");
            py::gil_scoped_release release;  // pure C++: other Python threads run meanwhile
            return Eigen::VectorXd(s.step(u, dt));
          },
          "u"_a, "dt"_a,
          "Hold the input u over [t, t + dt], integrate, and return the state at t + dt (the GIL is "
          "released meanwhile; one thread at a time per Simulator; Ctrl-C raises KeyboardInterrupt and leaves "
          "the Simulator at the start of the step).")
      .def(
          "reset",
          [](BoundSimulator& s, double t, const Eigen::VectorXd& x) {
            BusyGuard guard(s.busy, "Simulator.reset");
            s.reset(t, x);
          },
          "t"_a, "x"_a, "Restart at (t, x).")
      .def_property_readonly("t", &BoundSimulator::time, "Current time [s].")
      .def_property_readonly("x", &BoundSimulator::state, "Current state.")
      .def_property_readonly(
          "u", [](const BoundSimulator& s) { return Eigen::VectorXd(s.input()); }, "The input held now.")
      .def_property_readonly("stats", &BoundSimulator::stats, "The integrator's counters.")
      .def_property_readonly("restarts_after_failure", &BoundSimulator::restarts_after_failure,
                             "Samples the continue policy redid with a restart after a solver failure.");
}

}  // namespace simmodheli::bindings
