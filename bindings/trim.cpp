// Bindings of the trim solver (eqs. 25-28).
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/analysis/trim.hpp>

#include "bindings.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

void bind_trim(py::module_& m) {
  py::class_<TrimResult>(m, "TrimResult", "Raw result of the C++ trim solver.")
      .def(py::init<>())
      .def_readonly("success", &TrimResult::success)
      .def_readonly("message", &TrimResult::message)
      .def_readonly("beyond_limits", &TrimResult::beyond_limits)
      .def_readwrite("x", &TrimResult::x)
      .def_readwrite("u", &TrimResult::u)
      .def_readonly("residuals", &TrimResult::residuals)
      .def_readonly("residual_names", &TrimResult::residual_names)
      .def_readonly("residual_norm", &TrimResult::residual_norm)
      .def_readonly("function_evaluations", &TrimResult::function_evaluations)
      .def_readonly("jacobian_evaluations", &TrimResult::jacobian_evaluations)
      .def_readonly("iterations", &TrimResult::iterations);
  m.def(
      "trim",
      [](std::shared_ptr<Helicopter> model, double speed, double flight_path_angle, double turn_rate, double sideslip,
         double altitude, std::optional<TrimResult> guess, double tolerance, long max_evaluations,
         bool allow_beyond_limits, bool allow_inverted) {
        TrimCondition c{speed, flight_path_angle, turn_rate, sideslip, altitude};
        // guess is a copy: the Python object may change while the GIL is released.
        py::gil_scoped_release release;
        return trim(*model, c, guess ? &*guess : nullptr, tolerance, max_evaluations,
                    TrimChecks{allow_beyond_limits, allow_inverted});
      },
      "model"_a, "speed"_a, "flight_path_angle"_a, "turn_rate"_a, "sideslip"_a, "altitude"_a, "guess"_a = py::none(),
      "tolerance"_a = 1e-10, "max_evaluations"_a = 2000, "allow_beyond_limits"_a = false, "allow_inverted"_a = false,
      "Trim on a helix (eqs. 25-28) by Powell's hybrid method with the exact Jacobian, the GIL "
      "released; never raises for a solver failure (success False), ValueError for bad conditions. A converged "
      "iterate outside the state bounds, inverted (unless allow_inverted) or beyond the actuator limits (unless "
      "allow_beyond_limits; named in beyond_limits either way) is not a trim: success False, the message says why.");
}

}  // namespace simmodheli::bindings
