// Bindings of SimulatorBatch: N helicopters stepped in one call, the GIL released.
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/batch/simulator_batch.hpp>

#include "bindings.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

namespace {
using RowMatrix = SimulatorBatch::RowMatrix;

py::array_t<bool> failed_array(const SimulatorBatch& b) {
  py::array_t<bool> out(b.size());
  auto f = out.mutable_unchecked<1>();
  for (int i = 0; i < b.size(); ++i) f(i) = b.failed()[i] != 0;
  return out;
}
}  // namespace

void bind_simulator_batch(py::module_& m) {
  py::class_<SimulatorBatch>(m, "SimulatorBatch",
                             "N helicopters, each a Simulator (zero-order hold), stepped with one call. A member "
                             "whose solver fails is flagged (failed, messages) instead of raising, and is left out "
                             "of later steps until it is reset.")
      .def(py::init([](std::vector<std::shared_ptr<Helicopter>> models, const RowMatrix& x0,
                       const IntegratorOptions& options, InputChange on_input_change, int rk4_substeps) {
             std::vector<std::shared_ptr<const Helicopter>> cm(models.begin(), models.end());
             if (rk4_substeps != 0) return std::make_unique<SimulatorBatch>(std::move(cm), x0, RungeKutta4{rk4_substeps});
             return std::make_unique<SimulatorBatch>(std::move(cm), x0, options, on_input_change);
           }),
           "models"_a, "x0"_a, py::arg_v("options", IntegratorOptions(), "IntegratorOptions()"), "on_input_change"_a = InputChange::Continue,
           "rk4_substeps"_a = 0,
           "models: one HelicopterModel per member (same model options); x0: (N, n_states) initial states at "
           "t = 0; options: IntegratorOptions of every member's CVODE; on_input_change: InputChange policy; "
           "rk4_substeps: 0 for CVODE, n >= 1 for the classical Runge-Kutta method with n fixed substeps per "
           "step instead (no error control; options and on_input_change are then unused).")
      .def_property_readonly("rk4_substeps", &SimulatorBatch::rk4_substeps, "0 for CVODE, else RK4 substeps.")
      .def_property_readonly("size", &SimulatorBatch::size, "The number of members N.")
      .def_property_readonly("n_states", &SimulatorBatch::n_states)
      .def(
          "step",
          [](SimulatorBatch& b, const RowMatrix& inputs, double dt, std::optional<RowMatrix> wind,
             std::optional<py::array_t<bool, py::array::c_style | py::array::forcecast>> active) {
            const RowMatrix empty;
            std::vector<char> mask;
            if (active) {
              if (active->ndim() != 1 || active->shape(0) != b.size())
                throw std::invalid_argument("SimulatorBatch.step: active: expected " + std::to_string(b.size()) +
                                            " booleans, got shape of " + std::to_string(active->size()) + " values");
              auto a = active->unchecked<1>();
              mask.resize(b.size());
              for (int i = 0; i < b.size(); ++i) mask[i] = a(i) ? 1 : 0;
            }
            {
              py::gil_scoped_release release;  // pure C++ from here
              b.step(inputs, dt, wind ? *wind : empty, mask);
            }
            return py::make_tuple(RowMatrix(b.states()), failed_array(b));
          },
          "inputs"_a, "dt"_a, "wind"_a = py::none(), "active"_a = py::none(),
          "Hold inputs (N, 4) [rad] over dt [s] on each active, not failed member; wind: (N, 3) NED [m/s] held "
          "with them, or None to keep each member's; active: N booleans, or None for all. Returns (states "
          "(N, n_states), failed (N,) booleans).")
      .def(
          "reset",
          [](SimulatorBatch& b, int i, const Eigen::VectorXd& x, double t,
             std::optional<std::shared_ptr<Helicopter>> model) {
            if (model && *model) b.reset(i, *model, x, t);
            else b.reset(i, x, t);
          },
          "i"_a, "x"_a, "t"_a = 0.0, "model"_a = py::none(),
          "Restart member i at (t, x) in calm air, clearing its failure; with a model, on a new Simulator of "
          "that model.")
      .def_property_readonly("states", &SimulatorBatch::states, "The members' states, (N, n_states).")
      .def_property_readonly("failed", &failed_array, "Which members' solvers failed since their last reset.")
      .def_property_readonly(
          "messages",
          [](const SimulatorBatch& b) {
            std::vector<std::string> out;
            for (int i = 0; i < b.size(); ++i) out.push_back(b.message(i));
            return out;
          },
          "The SolverError message of each failed member ('' for the others).")
      .def("time", &SimulatorBatch::time, "i"_a, "The time of member i [s].")
      .def("model", [](const SimulatorBatch& b, int i) { return std::const_pointer_cast<Helicopter>(b.model(i)); },
           "i"_a, "The HelicopterModel of member i.")
      .def("stats", &SimulatorBatch::stats, "i"_a,
           "Member i's counters: CVODE's since its Simulator was made, or for RK4 the steps and right-hand sides.");
}

}  // namespace simmodheli::bindings
