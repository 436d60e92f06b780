#pragma once
// One binding function per C++ module of the library.
#include <pybind11/pybind11.h>

namespace simmodheli::bindings {
void bind_errors(pybind11::module_& m);
void bind_parameters(pybind11::module_& m);
void bind_integrator(pybind11::module_& m);
void bind_rigid_body(pybind11::module_& m);
void bind_helicopter(pybind11::module_& m);
void bind_simulation(pybind11::module_& m);
void bind_trim(pybind11::module_& m);
void bind_closed_form(pybind11::module_& m);
void bind_control(pybind11::module_& m);
void bind_simulator_batch(pybind11::module_& m);
void bind_wind(pybind11::module_& m);
void bind_fmu(pybind11::module_& m);
void bind_run_batch(pybind11::module_& m);
}  // namespace simmodheli::bindings
