// Bindings of the assembled helicopter model (eqs. 1-24).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/helicopter.hpp>

#include "bindings.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

void bind_helicopter(py::module_& m) {
  py::enum_<FlappingModel>(m, "FlappingModel")
      .value("dynamic", FlappingModel::Dynamic)
      .value("quasi_steady", FlappingModel::QuasiSteady);
  py::enum_<FlybarModel>(m, "FlybarModel")
      .value("second_order", FlybarModel::SecondOrder)
      .value("first_order", FlybarModel::FirstOrder)
      .value("none", FlybarModel::None);
  py::class_<Helicopter, std::shared_ptr<Helicopter>>(m, "HelicopterModel",
                                                       "The stateless C++ helicopter model.")
      .def(py::init([](const HelicopterParameters& p, FlappingModel f, FlybarModel b) {
             return std::make_shared<Helicopter>(p, ModelOptions{f, b});
           }),
           "params"_a, "flapping"_a = FlappingModel::Dynamic, "flybar"_a = FlybarModel::SecondOrder,
           "params: HelicopterParameters; flapping: dynamic or quasi_steady; flybar: second_order, "
           "first_order or none.")
      .def_property_readonly("n_states", &Helicopter::n_states)
      .def_property_readonly("state_names", &Helicopter::state_names)
      .def_property_readonly("input_names", &Helicopter::input_names)
      .def(
          "derivatives",
          [](const Helicopter& h, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
            Eigen::VectorXd d(h.n_states());
            h.derivatives(x, u, d);
            return d;
          },
          "x"_a, "u"_a, "dx/dt for the state x (state_names) and the inputs u (input_names) [SI, rad].")
      .def(
          "jacobian",
          [](const Helicopter& h, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
            Eigen::MatrixXd A(h.n_states(), h.n_states()), B(h.n_states(), kInputs);
            h.jacobian(x, u, A, B);
            return py::make_tuple(A, B);
          },
          "x"_a, "u"_a, "Exact Jacobians (automatic differentiation): (A = df/dx, B = df/du).");
}

}  // namespace simmodheli::bindings
